//! The paper's simulation study: Table I beside the paper's values, the other metrics, and
//! Theorem 3.1's figures, for every controller of a scenario, or of the starter scenario of any
//! URDF (`--urdf`). A controller that diverges is reported as diverged (when, which joint, why)
//! and the others are still reported; the exit code is non-zero only when no run completed, or
//! with `--strict` when any diverged.
//!
//! cargo run --release --example paper_table -- [--scenario PATH | --urdf PATH [--lock J=V]...
//!     [--balance-inertia]]
//!     [--plant analytic|rapier] [--json] [--csv DIR] [--figures DIR] [--sampling-study] [--strict]
//!     [--tuned DIR]... [--control-rate HZ]
//!     [--allow-long]
//!     [--write-scenario OUT.toml]

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::Parser;
use control::Run;
use study::{
    PAPER_TABLE_I, PlantKind, RateResult, RunReport, Scenario, StarterOptions, TheoremReport,
    WorkEstimate,
};

#[derive(Parser)]
#[command(about = "Run the paper's study (Table I, Theorem 3.1) on a scenario")]
struct Args {
    /// The scenario file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/paper.toml"))]
    scenario: PathBuf,
    /// Run the starter scenario of this URDF instead (a trajectory inside its ranges, every
    /// controller with gains chosen from its model).
    #[arg(long, value_name = "PATH.urdf", conflicts_with = "scenario")]
    urdf: Option<PathBuf>,
    /// With --urdf: lock a joint at a position, NAME=VALUE (rad or m); repeatable.
    #[arg(long = "lock", value_name = "NAME=VALUE", requires = "urdf",
          value_parser = |s: &str| study::scenario::settings::joint_lock(s).map_err(|e| e.to_string()))]
    lock: Vec<(String, f64)>,
    /// With --urdf: load links whose inertia no rigid body has (triangle inequality) with
    /// every principal moment set to their mean, with a warning (MuJoCo's balanceinertia).
    #[arg(long, requires = "urdf")]
    balance_inertia: bool,
    /// With --urdf: give each moving link without an <inertial> the body of its collision
    /// geometry (visual where it has none) at this density, kg/m^3 (1000: water, MuJoCo's
    /// default), or with mass=KG the density that makes them weigh KG together; a warning
    /// names every link so estimated.
    #[arg(long, value_name = "DENSITY|mass=KG", requires = "urdf",
          value_parser = |s: &str| study::scenario::settings::inertia_from_geometry(s).map_err(|e| e.to_string()))]
    inertia_from_geometry: Option<dynamics::InertiaFromGeometry>,
    /// With --urdf: write the starter scenario to this file (which must not exist) and exit.
    #[arg(long, value_name = "OUT.toml", requires = "urdf")]
    write_scenario: Option<PathBuf>,
    /// Exit with an error when any controller diverges (by default only when none completes).
    #[arg(long)]
    strict: bool,
    /// Run the best gains of a tune (DIR/best.toml, from `tune --out DIR`) in place of the
    /// scenario's gains for that law (added when the scenario does not name it); repeatable.
    #[arg(long, value_name = "DIR")]
    tuned: Vec<PathBuf>,
    /// Override the scenario's control rate, Hz (a tune's case, for instance).
    #[arg(long, value_name = "HZ")]
    control_rate: Option<f64>,
    /// The plant: the analytic model (RK4) or the rapier multibody.
    #[arg(long, value_enum, default_value_t = PlantKind::Analytic)]
    plant: PlantKind,
    /// Override the scenario's step for the chosen plant, s (RK4 step, or rapier step).
    #[arg(long, value_name = "SECONDS")]
    plant_step: Option<f64>,
    /// Print only one JSON object.
    #[arg(long)]
    json: bool,
    /// Write each controller's time series to DIR/<controller>.csv.
    #[arg(long, value_name = "DIR")]
    csv: Option<PathBuf>,
    /// Write the paper's Figs. 1-4, the sliding variables and a Table I figure to DIR, as PNG and
    /// SVG (fig1_positions, fig2_errors, fig3_perturbation, fig4_torques, fig_sliding,
    /// table1_rmse).
    #[arg(long, value_name = "DIR")]
    figures: Option<PathBuf>,
    /// Also run every controller at 1, 2, 5, 10, 20 and 50 kHz.
    #[arg(long)]
    sampling_study: bool,
    /// Run even when the estimated work is beyond 6e8 joint steps (plant steps weighted by their cost at the model's joint count: 2e8 steps of a 3-joint arm, 1.2e6 of a 60-joint chain) or 4.3 GB of recordings.
    #[arg(long)]
    allow_long: bool,
}

const RATES_HZ: [f64; 6] = [1e3, 2e3, 5e3, 10e3, 20e3, 50e3];

/// Set by the first Ctrl-C (or SIGTERM): the runs stop at their next control sample.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> std::process::ExitCode {
    study::install_interrupt_handler(&INTERRUPTED, None);
    let code = study::exit_code(run());
    if INTERRUPTED.load(Ordering::SeqCst) {
        // The conventional exit of a program stopped by SIGINT.
        return std::process::ExitCode::from(130);
    }
    code
}

fn run() -> Result<()> {
    let args = Args::parse();
    let starter_options = StarterOptions {
        balance_inertia: args.balance_inertia,
        inertia_from_geometry: args.inertia_from_geometry,
        ..StarterOptions::default()
    };
    let mut scenario = match &args.urdf {
        Some(urdf) => {
            if let Some(out) = &args.write_scenario {
                study::write_starter_scenario(urdf, &args.lock, &starter_options, out)?;
                emit(&format!(
                    "wrote {}: the starter scenario of {}; run it with --scenario {}\n",
                    out.display(),
                    urdf.display(),
                    out.display()
                ))?;
                return Ok(());
            }
            study::starter_scenario(urdf, &args.lock, &starter_options)?.0
        }
        None => Scenario::load(&args.scenario)?,
    };
    if let Some(rate) = args.control_rate {
        scenario
            .set_control_rate(rate)
            .map_err(|e| anyhow::anyhow!("--control-rate {rate}: expected {}", e.expected))?;
    }
    for dir in &args.tuned {
        let config = study::tune::load_best(dir, scenario.model.dof())?;
        match scenario
            .controllers
            .iter_mut()
            .find(|c| c.name() == config.name())
        {
            Some(c) => *c = config,
            None => scenario.controllers.push(config),
        }
    }
    // Output folders are checked before the run, so that a typo does not cost it.
    if let Some(dir) = &args.csv {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--csv: cannot create the folder {}", dir.display()))?;
        study::atomic_file::check_writable(&dir.join(CSV_MANIFEST))
            .with_context(|| format!("--csv: cannot write in {}", dir.display()))?;
    }
    if let Some(dir) = &args.figures {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--figures: cannot create the folder {}", dir.display()))?;
        study::atomic_file::check_writable(&dir.join("fig1_positions.png"))
            .with_context(|| format!("--figures: cannot write in {}", dir.display()))?;
    }
    if let Some(step) = args.plant_step {
        let step = study::scenario::settings::plant_step(step, scenario.config.control_period)
            .map_err(|e| anyhow::anyhow!("--plant-step {e}"))?;
        args.plant.set_step(&mut scenario.plants, step);
    }
    // The work is estimated before anything runs: a slip such as `duration = 1e9` is an error.
    let dof = scenario.model.dof();
    let runs = scenario.controllers.len();
    WorkEstimate::new(&scenario.config, args.plant, &scenario.plants, dof, runs)
        .check(args.allow_long)
        .with_context(|| match &args.urdf {
            // The starter chose the step; its file says why (stiff joint damping, and which
            // joints).
            Some(urdf) => format!(
                "the starter scenario of {} (its plant steps, and why, are in the file \
                 --write-scenario writes)",
                urdf.display()
            ),
            None => format!("scenario {}", scenario.path.display()),
        })?;
    if args.sampling_study {
        for rate in RATES_HZ {
            let mut config = scenario.config.clone();
            config.control_period = 1.0 / rate;
            config.record_metrics_only(); // as the sampling study runs
            WorkEstimate::new(&config, args.plant, &scenario.plants, dof, runs)
                .check(args.allow_long)
                .with_context(|| format!("--sampling-study at {rate} Hz"))?;
        }
    }
    let study_start = std::time::Instant::now();
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        args.plant,
        &scenario.config,
        &INTERRUPTED,
    )?;
    let study_wall_s = study_start.elapsed().as_secs_f64();
    // The runs come in the order of the controllers given.
    let reports: Vec<RunReport> = runs
        .iter()
        .zip(&scenario.controllers)
        .map(|(run, gains)| RunReport::of(run, &scenario.model).with_gains(gains))
        .collect();
    if INTERRUPTED.load(Ordering::SeqCst) {
        // Stopped by the user: say how far each run got, and write nothing else.
        for r in &reports {
            eprintln!("{}", r.summary());
        }
        return Ok(());
    }
    if let Some(dir) = &args.csv {
        for path in write_csv_folder(dir, &runs, &scenario, args.plant)? {
            eprintln!("wrote {}", path.display());
        }
    }
    let results: Vec<Run> = runs.into_iter().filter(Run::is_complete).collect();
    // The model bounds only serve Theorem 3.1, which needs the proposed law.
    // A Ctrl-C during the bounds or the sampling study drops that part, and the program
    // reports the complete runs.
    let theorem = match scenario.controller("proposed") {
        Some(_) => {
            let started = std::time::Instant::now();
            let bounds = study::model_bounds(&scenario, &INTERRUPTED)?;
            let seconds = started.elapsed().as_secs_f64();
            if bounds.is_none() {
                eprintln!("interrupted: Theorem 3.1 left out (its model bounds were not done)");
            }
            bounds.and_then(|b| study::theorem_report(&scenario, &b).map(|t| (t, seconds)))
        }
        None => None,
    };
    let rates = if args.sampling_study && !INTERRUPTED.load(Ordering::SeqCst) {
        let rates = study::sampling_study(&scenario, &RATES_HZ, args.plant, &INTERRUPTED)?;
        if rates.is_none() {
            eprintln!("interrupted: the sampling study left out");
        }
        rates
    } else {
        None
    };
    if let Some(dir) = &args.figures {
        let paper: &[(&str, [f64; 3])] = if scenario.name == "paper" {
            &PAPER_TABLE_I
        } else {
            &[]
        };
        for path in study::figure::paper_figures(
            &results,
            &scenario.model,
            scenario.config.transient_end,
            paper,
            dir,
        )? {
            eprintln!("wrote {}", path.display());
        }
    }
    if args.json {
        let json = serde_json::json!({
            "scenario": scenario.name,
            "scenario_file": scenario.path.display().to_string(),
            "plant": args.plant.name(),
            "controllers": reports,
            "study_wall_s": study_wall_s,
            "theorem": theorem.as_ref().map(|(t, _)| t),
            "bounds_wall_s": theorem.as_ref().map(|(_, s)| s),
            "paper_table_i": PAPER_TABLE_I.iter().map(|(name, v)| serde_json::json!({"name": name, "rmse_deg": v})).collect::<Vec<_>>(),
            "sampling_study": rates,
            "warnings": scenario.warnings,
        });
        emit(&format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        let report = print_report(
            &scenario,
            args.plant,
            &results,
            &reports,
            theorem.as_ref(),
            rates.as_deref(),
        )?;
        emit(&report)?;
    }
    let diverged: Vec<&str> = reports
        .iter()
        .filter(|r| !r.is_complete())
        .map(|r| r.controller.as_str())
        .collect();
    if results.is_empty() {
        anyhow::bail!("no controller completed the run (diverged: {diverged:?})");
    }
    if args.strict && !diverged.is_empty() {
        anyhow::bail!("--strict: diverged: {diverged:?}");
    }
    Ok(())
}

/// Writes the report to stdout. A closed or full stdout is an error that says the report was
/// not delivered (the exit code is then non-zero), never a panic.
fn emit(text: &str) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .context("the report could not be written to stdout")
}

fn print_report(
    scenario: &Scenario,
    plant: PlantKind,
    results: &[Run],
    reports: &[RunReport],
    theorem: Option<&(TheoremReport, f64)>,
    rates: Option<&[RateResult]>,
) -> Result<String, std::fmt::Error> {
    let mut out = String::new();
    writeln!(
        out,
        "Scenario `{}` ({}), plant: {plant}",
        scenario.name,
        scenario.path.display()
    )?;
    writeln!(
        out,
        "  {} s, control {} kHz, plant step {} us, saturation {}",
        scenario.config.duration,
        1e-3 / scenario.config.control_period,
        plant.step(&scenario.plants) * 1e6,
        if scenario.config.saturation.is_some() {
            "on"
        } else {
            "off"
        }
    )?;
    for w in &scenario.warnings {
        writeln!(out, "  warning: {w}")?;
    }
    for r in reports.iter().filter(|r| !r.is_complete()) {
        writeln!(out, "  {}", r.summary())?;
    }
    // The paper's figures are for its 3-joint CRS A465 only.
    let paper_arm = scenario.model.name() == "crs_a465" && scenario.model.dof() == 3;
    if paper_arm {
        writeln!(
            out,
            "\nTable I: position-tracking RMSE, degrees (this model | the paper)"
        )?;
    } else {
        writeln!(
            out,
            "\nPosition-tracking RMSE, degrees (mm for a prismatic joint, marked p)"
        )?;
    }
    write!(out, "{:<6}", "joint")?;
    for r in results {
        write!(out, " | {:>20}", r.controller)?;
    }
    writeln!(out)?;
    let n = scenario.model.dof();
    let rmse = |r: &control::Run, i: usize| {
        study::units::to_position_unit(scenario.model.joints()[i].kind, r.metrics.rmse[i])
    };
    for i in 0..n {
        // The metrics are in SI units: rad, or m for a prismatic joint.
        let prismatic = scenario.model.joints()[i].kind == dynamics::JointKind::Prismatic;
        write!(
            out,
            "{:<6}",
            format!("e{}{}", i + 1, if prismatic { " p" } else { "" })
        )?;
        for r in results {
            let paper = PAPER_TABLE_I
                .iter()
                .filter(|_| paper_arm)
                .find(|(name, _)| *name == r.controller)
                .and_then(|(_, v)| v.get(i));
            match paper {
                Some(p) => write!(out, " | {:>9.4} | {:>8.4}", rmse(r, i), p)?,
                None => write!(out, " | {:>9.4} | {:>8}", rmse(r, i), "-")?,
            }
        }
        writeln!(out)?;
    }
    writeln!(out, "\nPer joint, every controller:")?;
    for r in results {
        let m = &r.metrics;
        let fmt = |v: &[f64], p: usize| {
            v.iter()
                .map(|x| format!("{x:.p$}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            out,
            "  {} (sliding variable {}):",
            r.controller, r.sliding_symbol
        )?;
        if let Some(gains) = reports
            .iter()
            .find(|x| x.controller == r.controller)
            .and_then(|x| x.gains.as_ref())
        {
            writeln!(
                out,
                "    gains                    : {}",
                study::gains_text(gains)
            )?;
        }
        let units = if scenario
            .model
            .joints()
            .iter()
            .any(|j| j.kind == dynamics::JointKind::Prismatic)
        {
            "deg|mm"
        } else {
            "deg"
        };
        writeln!(
            out,
            "    max |e| after {} s, {units:<5}: [{}]",
            m.transient_end,
            fmt(
                &study::units::to_position_units(&scenario.model, &m.max_abs_e_after),
                4
            )
        )?;
        writeln!(
            out,
            "    RMS torque, N m          : [{}]",
            fmt(&m.rms_tau, 3)
        )?;
        writeln!(
            out,
            "    peak |torque|, N m       : [{}]",
            fmt(&m.max_abs_tau, 3)
        )?;
        writeln!(
            out,
            "    torque TV per s, N m/s   : [{}]",
            fmt(&m.torque_tv_per_s, 1)
        )?;
        match m.reach_time_s {
            Some(t) => writeln!(
                out,
                "    reaching time, ||{}|| <= {}: {t:.4} s",
                r.sliding_symbol, m.reach_band
            )?,
            None => writeln!(
                out,
                "    reaching time, ||{}|| <= {}: not reached",
                r.sliding_symbol, m.reach_band
            )?,
        }
        writeln!(out, "    wall time                : {:.3} s", r.wall_s)?;
    }
    if let Some((th, bounds_s)) = theorem {
        let f = &th.figures;
        let b = &th.inputs.bounds;
        writeln!(out, "\nTheorem 3.1 (proposed law):")?;
        writeln!(
            out,
            "  model bounds: lambda_h = {:.4} kg m^2, lambda_H = {:.4} kg m^2, k_c = {:.4}, k_g = {:.3} N m, lambda_max(D) = {}",
            b.lambda_h, b.lambda_big_h, b.k_c, b.k_g, th.inputs.d_max
        )?;
        writeln!(
            out,
            "  (estimates from {} states sampled inside the joint ranges, {bounds_s:.2} s; not guaranteed bounds)",
            b.states
        )?;
        writeln!(
            out,
            "  trajectory: v_max = {:.4} rad/s, a_max = {:.4} rad/s^2; ||s(t0)|| = {:.4} rad/s; p_max = {:.3} N m",
            th.inputs.v_max,
            th.inputs.a_max,
            th.inputs.s0.iter().map(|x| x * x).sum::<f64>().sqrt(),
            th.inputs.p_max
        )?;
        writeln!(
            out,
            "  (18) s_max = {:.4}, (20) e_max = {:.4}, (21) de_max = {:.4}",
            f.s_max, f.e_max, f.de_max
        )?;
        writeln!(
            out,
            "  (22) tau_a,max = {:.2} N m, (23) alpha_max = {:.2} N m",
            f.tau_a_max, f.alpha_max
        )?;
        writeln!(
            out,
            "  (12) k_v = lambda_min(K_v) = {} {} alpha_max e^(lambda_s/2e) = {:.2}: condition {}",
            f.k_v,
            if f.condition_12 { ">" } else { "<=" },
            f.k_v_required,
            if f.condition_12 { "holds" } else { "FAILS" }
        )?;
        match (f.t_s2, f.t_max) {
            (Some(t2), Some(tm)) => writeln!(
                out,
                "  (35) T_s1 = {:.3} s, (41) T_s2 = {:.4} s, (13) T_max = {:.3} s",
                f.t_s1, t2, tm
            )?,
            _ => writeln!(
                out,
                "  (35) T_s1 = {:.3} s; T_s2 and T_max do not exist since (12) fails",
                f.t_s1
            )?,
        }
        if let Some(r) = results.iter().find(|r| r.controller == "proposed") {
            match r.metrics.reach_time_s {
                Some(t) => writeln!(
                    out,
                    "  measured reaching time (||s|| <= {}): {t:.4} s",
                    r.metrics.reach_band
                )?,
                None => writeln!(out, "  measured: ||s|| did not settle in the band")?,
            }
        }
    }
    if let Some(rates) = rates {
        writeln!(
            out,
            "\nSampling-rate study (RMSE per joint, degrees; mm for a prismatic joint):"
        )?;
        for r in rates {
            match (&r.metrics, r.diverged_at_s) {
                (Some(m), _) => writeln!(
                    out,
                    "  {:<16} {:>5} kHz: stable,   RMSE [{}]",
                    r.controller,
                    r.control_rate_hz / 1e3,
                    (0..m.rmse_deg.len())
                        .map(|i| format!("{:.4}", m.rmse(i).unwrap_or(f64::NAN)))
                        .collect::<Vec<_>>()
                        .join(", ")
                )?,
                (None, Some(t)) => writeln!(
                    out,
                    "  {:<16} {:>5} kHz: DIVERGED at t = {t:.4} s",
                    r.controller,
                    r.control_rate_hz / 1e3
                )?,
                (None, None) => writeln!(
                    out,
                    "  {:<16} {:>5} kHz: failed",
                    r.controller,
                    r.control_rate_hz / 1e3
                )?,
            }
        }
    }
    Ok(out)
}

/// The file `--csv DIR` writes last, listing the run's files: what an earlier run into DIR
/// wrote and this one does not is removed by the list, never by a guess.
const CSV_MANIFEST: &str = "manifest.json";

/// Writes every run's recording as `DIR/<controller>.csv` (a run that stopped early too: its
/// samples up to the stop) and `DIR/manifest.json` naming them, each run's status and why it
/// stopped, as one set (every file written before any replaces its predecessor, the manifest
/// last); files that the previous manifest in DIR listed and this run does not write are
/// removed, so that no stale `<controller>.csv` of an earlier run (a law that diverged this
/// time and completed then) sits beside this run's. Returns the paths written.
fn write_csv_folder(
    dir: &Path,
    runs: &[Run],
    scenario: &study::Scenario,
    plant: PlantKind,
) -> Result<Vec<PathBuf>> {
    let manifest_path = dir.join(CSV_MANIFEST);
    let earlier: Vec<String> = std::fs::read_to_string(&manifest_path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            v["runs"].as_array().map(|runs| {
                runs.iter()
                    .filter_map(|r| r["file"].as_str().map(str::to_string))
                    .collect()
            })
        })
        .unwrap_or_default();
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    let mut listed = Vec::new();
    for r in runs {
        let name = format!("{}.csv", r.controller);
        files.push((dir.join(&name), csv_text(r, &scenario.model)?));
        listed.push(serde_json::json!({
            "controller": r.controller,
            "file": name,
            "status": if r.is_complete() { "complete" } else { "stopped" },
            "stop": r.stop.as_ref().map(|e| e.to_string()),
            "samples": r.recording.len(),
        }));
    }
    let manifest = serde_json::json!({
        "scenario": scenario.name,
        "plant": plant.to_string(),
        "runs": listed,
    });
    files.push((manifest_path, format!("{manifest:#}\n")));
    let set: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, t)| (p.as_path(), t.as_bytes()))
        .collect();
    study::atomic_file::write_set_replacing(&set)
        .with_context(|| format!("--csv: cannot write the files in {}", dir.display()))?;
    for stale in earlier {
        // Only a plain file name that this run did not write (the manifest is ours, but a
        // hand-edited one must not reach outside DIR).
        let plain = Path::new(&stale).file_name() == Some(std::ffi::OsStr::new(&stale));
        if plain
            && !files
                .iter()
                .any(|(p, _)| p.file_name() == Some(stale.as_ref()))
        {
            let path = dir.join(&stale);
            if std::fs::remove_file(&path).is_ok() {
                eprintln!(
                    "removed {} (an earlier run's; this run has no such controller)",
                    path.display()
                );
            }
        }
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// One controller's recording as CSV text. Columns: `t_s`, then per joint `q`, `q_d`,
/// `e`, the sliding variable, `tau`, `tau_p`, each with its unit in the name (`q1_rad`,
/// `s1_rad_per_s`, `tau1_Nm`; `m`, `m_per_s` and `N` for a prismatic joint), in SI units,
/// radians (not degrees).
fn csv_text(r: &Run, model: &dynamics::Model) -> Result<String> {
    let rec = &r.recording;
    let n = rec.n;
    let units = |i: usize| match model.joints().get(i).map(|j| j.kind) {
        Some(dynamics::JointKind::Prismatic) => ("m", "m_per_s", "N"),
        _ => ("rad", "rad_per_s", "Nm"),
    };
    let mut text = String::new();
    let mut header = vec!["t_s".to_string()];
    for (name, unit) in [
        ("q", 0),
        ("q_d", 0),
        ("e", 0),
        (r.sliding_symbol, 1),
        ("tau", 2),
        ("tau_p", 2),
    ] {
        header.extend((0..n).map(|i| {
            let (position, rate, effort) = units(i);
            let u = [position, rate, effort][unit];
            format!("{name}{}_{u}", i + 1)
        }));
    }
    writeln!(text, "{}", header.join(","))?;
    for k in 0..rec.len() {
        write!(text, "{}", rec.t[k])?;
        for series in [&rec.q, &rec.q_d, &rec.e, &rec.s, &rec.tau, &rec.tau_p] {
            for v in &series[k * n..(k + 1) * n] {
                write!(text, ",{v}")?;
            }
        }
        writeln!(text)?;
    }
    Ok(text)
}
