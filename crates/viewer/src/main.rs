//! `viewer`: runs a scenario's controllers and shows them in Rerun, live or as a recording.

mod args;
mod blueprint;
mod log_scene;
mod log_series;
mod mesh_assets;
mod output;
mod palette;
mod simulate;

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Parser;
use control::{EventKind, Run};
use study::Scenario;

use crate::args::Args;
use crate::output::Target;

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
    // The work is estimated before anything runs: a slip such as `--duration 1e9` is an error.
    study::WorkEstimate::new(
        &scenario.config,
        args.plant,
        &scenario.plants,
        scenario.model.dof(),
        sections.len(),
    )
    .check(args.allow_long)?;
    let start = Instant::now();
    let runs = study::run_controllers_interruptible(
        &scenario,
        &sections,
        args.plant,
        &scenario.config,
        &INTERRUPTED,
    )?;
    let sim_wall = start.elapsed().as_secs_f64();
    for (run, law) in runs.iter().zip(&sections) {
        eprintln!("{}", study::RunReport::of(run, &scenario.model).summary());
        eprintln!("  gains: {}", study::gains_text(law));
    }

    let log_start = Instant::now();
    let (rec, storage) = rerun::RecordingStreamBuilder::new("smc_arm").memory()?;
    let warnings = log_all(&rec, &scenario, &runs, &sections, &args)?;
    let names: Vec<&str> = runs.iter().map(|r| r.controller.as_str()).collect();
    let v_s = runs.iter().any(|r| r.controller == "proposed");
    blueprint::blueprint(&scenario.model, &names, scenario.config.transient_end, v_s)
        .send(&rec, rerun::blueprint::BlueprintActivation::default())?;
    rec.flush_blocking()?;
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
    let message = output::deliver(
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

/// Logs the scene, the series and the events; returns warnings for the user.
fn log_all(
    rec: &rerun::RecordingStream,
    scenario: &Scenario,
    runs: &[Run],
    laws: &[control::LawConfig],
    args: &Args,
) -> Result<Vec<String>> {
    let model = &scenario.model;
    let mut warnings = Vec::new();
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    // The model bounds serve only V_s of (15) (the proposed law's Lyapunov function, drawn for
    // every controller beside it) and Theorem 3.1: computed only when that law runs.
    let bounds = if runs.iter().any(|r| r.controller == "proposed") {
        let started = Instant::now();
        let bounds =
            study::model_bounds_interruptible(scenario, &INTERRUPTED).context("model bounds")?;
        match &bounds {
            Some(b) => eprintln!(
                "model bounds (Theorem 3.1): {} states, {:.2} s",
                b.states,
                started.elapsed().as_secs_f64()
            ),
            None => eprintln!("interrupted: V_s and Theorem 3.1 left out (no model bounds)"),
        }
        bounds
    } else {
        None
    };
    // The command line's package folders first, then the scenario's, then the environment.
    let mut packages = dynamics::PackagePaths::from_env();
    for (name, dir) in args.package_paths.iter().chain(&scenario.package_paths) {
        packages = packages.with_package(name.clone(), dir.clone());
    }
    let urdf_dir = scenario
        .urdf
        .parent()
        .map_or_else(|| std::path::PathBuf::from("."), |p| p.to_path_buf());
    let mut meshes = mesh_assets::MeshAssets::new(packages, &urdf_dir);
    // The URDF's visual geometry, or with --collision its collision geometry.
    let role = if args.collision {
        dynamics::ShapeRole::Collision
    } else {
        dynamics::ShapeRole::Visual
    };
    let extent = match runs.first() {
        Some(run) => log_scene::RobotExtent::of(model, run)?,
        None => log_scene::RobotExtent {
            reach: 0.4,
            height: 1.0,
        },
    };
    log_scene::log_frame(rec, extent, runs.len())?;
    for (k, run) in runs.iter().enumerate() {
        log_scene::log_arm(rec, model, run, k, runs.len(), extent, role, &mut meshes)?;
        let lambda_h = bounds.as_ref().map(|b| b.lambda_h);
        log_series::log_controller(rec, model, lambda_h, run, k)?;
    }
    log_scene::log_shared_meshes(rec, model, runs, extent, role, &mut meshes)?;
    warnings.extend(meshes.take_warnings());
    if let Some(longest) = runs.iter().max_by_key(|r| r.recording.len()) {
        log_series::log_shared(rec, model, longest)?;
    }
    // Events: the runs' own (perturbation on, saturation, reaching, a stop), and Theorem 3.1.
    let mut events: Vec<(f64, String, &str)> = Vec::new();
    // The gains each controller ran with, at the start (runs come in the order of the laws).
    for (run, law) in runs.iter().zip(laws) {
        events.push((
            scenario.config.t0,
            format!("{}: gains {}", run.controller, study::gains_text(law)),
            "INFO",
        ));
    }
    for run in runs {
        for e in &run.events {
            let level = match e.kind {
                EventKind::Stopped { .. } => "WARN",
                _ => "INFO",
            };
            events.push((e.t, format!("{}: {e}", run.controller), level));
        }
    }
    let t0 = scenario.config.t0;
    if let Some(th) = bounds
        .as_ref()
        .and_then(|b| study::theorem_report(scenario, b))
    {
        match th.figures.t_max {
            Some(t_max) => events.push((
                t0 + t_max,
                format!(
                    "Theorem 3.1: s reaches zero by T_max = {t_max:.3} s (T_s1 = {:.3} s)",
                    th.figures.t_s1
                ),
                "INFO",
            )),
            None => events.push((
                t0,
                format!(
                    "Theorem 3.1: condition (12) fails (k_v = lambda_min(K_v) = {} <= {:.1} N m): no T_max for this scenario",
                    th.figures.k_v, th.figures.k_v_required
                ),
                "WARN",
            )),
        }
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let t_end = t0 + scenario.config.duration;
    for (t, message, level) in events {
        rec.set_duration_secs(
            "sim_time",
            if t.is_finite() {
                t.clamp(t0, t_end)
            } else {
                t0
            },
        );
        rec.log("events", &rerun::TextLog::new(message).with_level(level))?;
    }
    Ok(warnings)
}
