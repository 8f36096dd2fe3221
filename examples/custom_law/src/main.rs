//! A control law of one's own, in one file, without forking the crates: `my_pd`, PD with
//! gravity compensation, tau = -Kp e - Kd de + g(q), registered beside the built-in laws and
//! run on the paper scenario with `proposed` and `sfssmc`.
//!
//! ```text
//! cargo run -p custom-law [-- --save FILE.rrd]
//! ```
//!
//! It prints each controller's RMSE per joint; with `--save` it writes the viewer's recording
//! of the three runs (open it with `rerun FILE.rrd`). This file is the recipe for a new law
//! (docs/ARCHITECTURE.md): a `Spec` as scenario files write the gains, checked `Gains`, and
//! `impl Law`; nothing of it is under `crates/`. Its test runs in `cargo test --workspace`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use control::{ControlError, Gain, GainError, Law, Nominal, Registry, Sample};
use dynamics::Model;
use serde::{Deserialize, Serialize};
use study::{PlantKind, Scenario};

/// The gains as a scenario file writes them (`[[controllers]]`, `law = "my_pd"`): each one
/// value or one per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MyPdSpec {
    /// Kp, N m/rad.
    kp: Gain,
    /// Kd, N m s/rad.
    kd: Gain,
}

/// The gains checked for a model: one per joint, each finite and > 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
struct MyPdGains {
    kp: Vec<f64>,
    kd: Vec<f64>,
}

/// PD + gravity compensation with the nominal model's g(q).
#[derive(Clone, Debug)]
struct MyPd {
    gains: MyPdGains,
    nominal: Nominal,
}

impl Law for MyPd {
    const NAME: &'static str = "my_pd";
    type Spec = MyPdSpec;
    type Gains = MyPdGains;

    fn default_spec() -> MyPdSpec {
        MyPdSpec {
            kp: 400.0.into(),
            kd: 40.0.into(),
        }
    }

    /// The one place the gains are checked (the error names the gain, its value and what it
    /// must be).
    fn parse(spec: &MyPdSpec, n: usize) -> Result<MyPdGains, GainError> {
        Ok(MyPdGains {
            kp: spec.kp.resolve("kp", n, control::Range::Positive)?,
            kd: spec.kd.resolve("kd", n, control::Range::Positive)?,
        })
    }

    fn new(gains: MyPdGains, model: &Model) -> Result<Self, ControlError> {
        Ok(Self {
            gains,
            nominal: Nominal::new(model),
        })
    }

    /// The sliding variable recorded is s = de + (Kp / Kd) e, the PD's own error surface.
    fn torque(
        &mut self,
        x: &Sample<'_>,
        s: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let (model, data) = self.nominal.model_and_data();
        let g = model.gravity(data, x.q).map_err(|e| ControlError::Model {
            controller: Self::NAME,
            source: Box::new(e),
        })?;
        let k = &self.gains;
        for i in 0..s.len() {
            let (e, de) = x.errors(i);
            s[i] = de + k.kp[i] / k.kd[i] * e;
            tau[i] = -k.kp[i] * e - k.kd[i] * de + g[i];
        }
        Ok(())
    }
}

/// The built-in laws and `my_pd`.
fn registry() -> Result<Registry> {
    let mut registry = Registry::builtin().clone();
    registry.register::<MyPd>()?;
    Ok(registry)
}

/// The paper scenario with a `my_pd` table added, read by the scenario loader with `registry`
/// (so that a scenario file of one's own can name the law too).
fn scenario(registry: &Registry) -> Result<Scenario> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/paper.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let text = format!("{text}\n[[controllers]]\nlaw = \"my_pd\"\nkp = 400.0\nkd = 40.0\n");
    Ok(Scenario::from_toml_with(&text, &path, registry)?)
}

fn main() -> Result<()> {
    let save = parse_args()?;
    let registry = registry()?;
    let scenario = scenario(&registry)?;
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )?;
    println!(
        "{}: RMSE of e over the run, deg per joint (the paper's Table I measure)",
        scenario.name
    );
    for run in &runs {
        let rmse: Vec<String> = run
            .metrics
            .rmse
            .iter()
            .map(|e| format!("{:>8.4}", e.to_degrees()))
            .collect();
        let status = if run.is_complete() { "" } else { " (stopped)" };
        println!("  {:<16} {}{status}", run.controller, rmse.join("  "));
    }
    if let Some(path) = save {
        let (warnings, bytes) = viewer::save_recording(
            &path,
            &scenario,
            &runs,
            &scenario.controllers,
            &viewer::RecordOptions::default(),
        )?;
        for w in warnings {
            eprintln!("warning: {w}");
        }
        println!(
            "saved the recording ({:.1} MB) to {}; open it with: rerun {}",
            bytes as f64 / 1e6,
            path.display(),
            path.display()
        );
    }
    Ok(())
}

/// `--save FILE.rrd`, or nothing.
fn parse_args() -> Result<Option<PathBuf>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(None),
        [flag, path] if flag == "--save" => Ok(Some(PathBuf::from(path))),
        _ => anyhow::bail!("usage: custom_law [--save FILE.rrd]; got {args:?}"),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The recipe, end to end: `my_pd` is read from a scenario table by the registry, runs
    /// beside the built-in laws, and gives the very bits of the built-in `pd_gravity` with the
    /// same gains (the same law written again: tau = -Kp e - Kd de + g(q)), on the paper
    /// scenario shortened to 0.5 s; the recording of the three runs is written whole.
    #[test]
    fn a_law_from_outside_the_crates_runs_and_records_like_a_built_in_one() {
        let mut registry = registry().unwrap();
        assert!(registry.register::<MyPd>().is_err(), "registered twice");
        let mut scenario = scenario(&registry).unwrap();
        scenario.set_duration(0.5).unwrap();
        let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name()).collect();
        assert_eq!(names, ["proposed", "sfssmc", "my_pd"]);
        let pd = registry
            .spec(
                "pd_gravity",
                toml::Value::Table(toml::from_str("kp = 400.0\nkd = 40.0\nlambda = 10.0").unwrap()),
            )
            .unwrap()
            .check(3)
            .unwrap();
        let mut laws = scenario.controllers.clone();
        laws.push(pd);
        let runs = study::run_controllers(
            &scenario,
            &laws,
            PlantKind::Analytic,
            &scenario.config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap();
        assert!(runs.iter().all(|r| r.is_complete()), "{:?}", runs[2].stop);
        let (mine, builtin) = (&runs[2].recording, &runs[3].recording);
        assert!(mine.len() > 100);
        assert_eq!(mine.q, builtin.q);
        assert_eq!(mine.tau, builtin.tau);
        assert_eq!(mine.s, builtin.s);

        let dir = std::env::temp_dir().join(format!("smc_arm_custom_law_{}", std::process::id()));
        let path = dir.join("custom_law.rrd");
        let (_, bytes) = viewer::save_recording(
            &path,
            &scenario,
            &runs[..3],
            &scenario.controllers,
            &viewer::RecordOptions::default(),
        )
        .unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().len() as usize, bytes);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
