//! The viewer's logging as a library: a study's runs as a Rerun recording (the arms' poses
//! under `world/<law>`, meshes under `world/meshes`, each law's errors, sliding variables and
//! torques as series, events, and the blueprint), streamed or saved as an `.rrd` file. The
//! `viewer` binary is built on it; so is `examples/custom_law`, whose own law is recorded
//! beside the built-in ones.

mod blueprint;
mod blueprint_stream;
mod log_scene;
mod log_series;
mod mesh_assets;
mod output;
mod palette;
mod plot_frame;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result};
use control::{EventKind, Run};
use study::Scenario;

pub use output::{Target, deliver};

/// What the recording draws beyond the runs.
#[derive(Clone, Debug, Default)]
pub struct RecordOptions {
    /// Where a `package://NAME/...` mesh's package is (before the scenario's own
    /// `package_paths`, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and the folders above the URDF).
    pub package_paths: Vec<(String, PathBuf)>,
    /// Draw the URDF's collision geometry instead of its visual geometry.
    pub collision: bool,
}

/// Logs `runs` of `scenario` (run with `laws`, in order) into `rec`: the scene, the series,
/// the events and the blueprint. The model bounds of Theorem 3.1 are computed when the
/// proposed law ran (`interrupt` stops that computation). Returns warnings for the user
/// (meshes that could not be drawn).
pub fn log_runs(
    rec: &rerun::RecordingStream,
    scenario: &Scenario,
    runs: &[Run],
    laws: &[control::LawConfig],
    options: &RecordOptions,
    interrupt: &AtomicBool,
) -> Result<Vec<String>> {
    let (warnings, plots, extent) = log_all(rec, scenario, runs, laws, options, interrupt)?;
    let names: Vec<&str> = runs.iter().map(|r| r.controller.as_str()).collect();
    let v_s = runs.iter().any(|r| r.controller == "proposed");
    // Every run of one viewer invocation is on one plant: the 3D view's title says which.
    let mut plants: Vec<&str> = runs.iter().map(|r| r.plant.as_str()).collect();
    plants.dedup();
    let layout = blueprint::blueprint(
        &scenario.model,
        &names,
        &plants.join(", "),
        scenario.config.transient_end,
        v_s,
        &plots,
        extent.eye(runs.len()),
    );
    blueprint_stream::send(rec, layout, "sim_time")?;
    rec.flush_blocking()?;
    Ok(warnings)
}

/// [`log_runs`] into a recording saved whole at `path` (an `.rrd` file that `rerun PATH`
/// opens); returns the warnings and the file's size in bytes.
pub fn save_recording(
    path: &Path,
    scenario: &Scenario,
    runs: &[Run],
    laws: &[control::LawConfig],
    options: &RecordOptions,
) -> Result<(Vec<String>, usize)> {
    let (rec, storage) = rerun::RecordingStreamBuilder::new("smc_arm").memory()?;
    let warnings = log_runs(&rec, scenario, runs, laws, options, &AtomicBool::new(false))?;
    let bytes = output::encode(&storage.take())?;
    output::write_atomic(&bytes, path)?;
    Ok((warnings, bytes.len()))
}

/// Logs the scene, the series and the events; returns warnings for the user, the series'
/// sketches (for the plots' ranges and legends) and the robot's extent (for the 3D eye).
fn log_all(
    rec: &rerun::RecordingStream,
    scenario: &Scenario,
    runs: &[Run],
    laws: &[control::LawConfig],
    args: &RecordOptions,
    interrupt: &AtomicBool,
) -> Result<(Vec<String>, plot_frame::Plots, log_scene::RobotExtent)> {
    let model = &scenario.model;
    let mut warnings = Vec::new();
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    // The model bounds serve only V_s of (15) (the proposed law's Lyapunov function, drawn for
    // every controller beside it) and Theorem 3.1: computed only when that law runs.
    let bounds = if runs.iter().any(|r| r.controller == "proposed") {
        let started = Instant::now();
        let bounds = study::model_bounds(scenario, interrupt).context("model bounds")?;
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
    let packages = dynamics::PackagePaths::from_env()
        .with_packages(args.package_paths.iter().chain(&scenario.package_paths));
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
        None => log_scene::RobotExtent::unknown(),
    };
    log_scene::log_frame(rec, extent, runs.len())?;
    let t0 = scenario.config.t0;
    let mut plots = plot_frame::Plots::new(
        [t0, t0 + scenario.config.duration],
        scenario.config.transient_end,
    );
    let samples = runs.iter().map(|r| r.recording.len()).max().unwrap_or(0);
    let stride =
        log_scene::pose_stride(model, role, samples, scenario.config.duration, &mut meshes);
    for (k, run) in runs.iter().enumerate() {
        log_scene::log_arm(
            rec,
            model,
            run,
            k,
            runs.len(),
            extent,
            role,
            stride,
            &mut meshes,
        )?;
        let lambda_h = bounds.as_ref().map(|b| b.lambda_h);
        log_series::log_controller(rec, &mut plots, model, lambda_h, run, k)?;
    }
    log_scene::log_shared_meshes(rec, model, runs, extent, role, stride, &mut meshes)?;
    warnings.extend(meshes.take_warnings());
    if let Some(longest) = runs.iter().max_by_key(|r| r.recording.len()) {
        log_series::log_shared(rec, &mut plots, model, longest)?;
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
    Ok((warnings, plots, extent))
}
