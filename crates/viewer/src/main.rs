//! `viewer`: runs a scenario's controllers and shows them in Rerun, live or as a recording.

mod args;
mod simulate;

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Parser;
use study::Scenario;
use viewer::{RecordOptions, Target};

use crate::args::Args;

/// Set by the first Ctrl-C (or SIGTERM): the runs stop at their next control sample and what
/// they recorded is saved.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> std::process::ExitCode {
    study::install_interrupt_handler(
        &INTERRUPTED,
        Some(
            "interrupted: stopping the runs and saving what they recorded (press Ctrl-C again to quit at once)",
        ),
    );
    let code = study::exit_code(run());
    if INTERRUPTED.load(Ordering::SeqCst) && code == std::process::ExitCode::SUCCESS {
        // The conventional exit of a program stopped by SIGINT, after it saved its work.
        return std::process::ExitCode::from(130);
    }
    code
}

fn run() -> Result<()> {
    let args = Args::parse();
    if let Some(path) = &args.save {
        study::atomic_file::check_writable(path)
            .with_context(|| format!("--save {}: cannot write there", path.display()))?;
    }
    // Checked before the run, so that a typo does not cost it.
    if !(args.viewer_timeout.is_finite()
        && args.viewer_timeout > 0.0
        && args.viewer_timeout <= 86_400.0)
    {
        bail!(
            "--viewer-timeout {:e}: expected a value > 0 s and at most one day (86400 s)",
            args.viewer_timeout
        );
    }
    let mut scenario = match &args.urdf {
        Some(urdf) => {
            let options = study::StarterOptions {
                balance_inertia: args.balance_inertia,
                inertia_from_geometry: args.inertia_from_geometry,
                ..study::StarterOptions::default()
            };
            if let Some(out) = &args.write_scenario {
                study::write_starter_scenario(urdf, &args.lock, &options, out)?;
                // The file is written: a closed stdout loses only this notice.
                let _ = writeln!(
                    std::io::stdout(),
                    "wrote {}: the starter scenario of {}; run it with --scenario {}",
                    out.display(),
                    urdf.display(),
                    out.display()
                );
                return Ok(());
            }
            study::starter_scenario(urdf, &args.lock, &options)?.0
        }
        None => Scenario::load(&args.scenario)?,
    };
    apply_overrides(&mut scenario, &args)?;
    let sections =
        simulate::choose_controllers(&scenario, control::Registry::builtin(), &args.controllers)?;
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
    let plant = match args.plant {
        Some(plant) => plant,
        None if scenario.model.has_mimic() => {
            eprintln!(
                "note: {} has mimic joints, which rapier's independent multibody joints cannot follow: running on the analytic plant",
                scenario.model.name()
            );
            study::PlantKind::Analytic
        }
        None => study::PlantKind::Rapier,
    };
    // The work is estimated before anything runs: a slip such as `--duration 1e9` is an error.
    study::WorkEstimate::new(
        &scenario.config,
        plant,
        &scenario.plants,
        scenario.model.dof(),
        sections.len(),
    )
    .check(args.allow_long)?;
    let start = Instant::now();
    let runs = study::run_controllers(&scenario, &sections, plant, &scenario.config, &INTERRUPTED)?;
    let sim_wall = start.elapsed().as_secs_f64();
    for (run, law) in runs.iter().zip(&sections) {
        eprintln!("{}", study::RunReport::of(run, &scenario.model).summary());
        eprintln!("  gains: {}", study::gains_text(law));
    }

    let log_start = Instant::now();
    let (rec, storage) = rerun::RecordingStreamBuilder::new("smc_arm").memory()?;
    let options = RecordOptions {
        package_paths: args.package_paths.clone(),
        collision: args.collision,
    };
    let warnings = viewer::log_runs(&rec, &scenario, &runs, &sections, &options, &INTERRUPTED)?;
    let log_wall = log_start.elapsed().as_secs_f64();
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    eprintln!("simulation {sim_wall:.3} s, logging {log_wall:.3} s");

    let fallback = unused_path(&scenario.name);
    let interrupted = INTERRUPTED.load(Ordering::SeqCst);
    let target = match (&args.save, args.spawn, &args.connect) {
        (Some(path), _, _) => Target::Save(path.clone()),
        // An interrupted user wants the program to end: saved, not shown.
        (None, _, _) if interrupted => Target::Save(fallback.clone()),
        (None, true, _) => Target::Spawn,
        (None, false, Some(url)) => Target::Connect(url.clone()),
        (None, false, None) => Target::Auto(fallback.clone()),
    };
    let message = viewer::deliver(
        &storage,
        &target,
        &fallback,
        Duration::from_secs_f64(args.viewer_timeout),
    )?;
    // The recording is delivered: a closed or full stdout loses only this notice.
    let _ = writeln!(std::io::stdout(), "{message}");
    Ok(())
}

/// `<name>.rrd` in the current folder, or `<name>_2.rrd`, `<name>_3.rrd`, ... when it exists:
/// a recording the user did not name never replaces an earlier one.
fn unused_path(name: &str) -> PathBuf {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem = if stem.trim_matches('.').is_empty() {
        "recording".to_string()
    } else {
        stem
    };
    let first = PathBuf::from(format!("{stem}.rrd"));
    if !first.exists() {
        return first;
    }
    (2..)
        .map(|k| PathBuf::from(format!("{stem}_{k}.rrd")))
        .find(|p| !p.exists())
        .unwrap_or(first)
}

/// The command line's overrides, with the scenario loader's own range checks.
fn apply_overrides(scenario: &mut Scenario, args: &Args) -> Result<()> {
    if let Some(d) = args.duration {
        scenario
            .set_duration(d)
            .map_err(|e| anyhow::anyhow!("--duration {e}"))?;
    }
    if let Some(rate) = args.control_rate {
        scenario
            .set_control_rate(rate)
            .map_err(|e| anyhow::anyhow!("--control-rate {e}"))?;
    }
    scenario
        .set_record_rate(args.log_rate)
        .map_err(|e| anyhow::anyhow!("--log-rate {e}"))?;
    Ok(())
}
