//! The paper's simulation study: Table I beside the paper's values, the other metrics, and
//! Theorem 3.1's figures, for every controller of a scenario.
//!
//! cargo run --release --example paper_table -- [--scenario PATH] [--plant analytic|rapier]
//!     [--json] [--csv DIR] [--sampling-study]

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Parser;
use control::Run;
use study::{PAPER_TABLE_I, PlantKind, RateResult, Scenario, TheoremReport};

#[derive(Parser)]
#[command(about = "Run the paper's study (Table I, Theorem 3.1) on a scenario")]
struct Args {
    /// The scenario file.
    #[arg(long, default_value = "assets/scenarios/paper.toml")]
    scenario: PathBuf,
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
    /// Also run every controller at 1, 2, 5, 10, 20 and 50 kHz.
    #[arg(long)]
    sampling_study: bool,
}

const RATES_HZ: [f64; 6] = [1e3, 2e3, 5e3, 10e3, 20e3, 50e3];

fn main() -> Result<()> {
    let args = Args::parse();
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(step) = args.plant_step {
        let step = study::scenario::settings::plant_step(step, scenario.config.control_period)
            .map_err(|e| anyhow::anyhow!("--plant-step {e}"))?;
        args.plant.set_step(&mut scenario.plants, step);
    }
    let study_start = std::time::Instant::now();
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        args.plant,
        &scenario.config,
    )?;
    let study_wall_s = study_start.elapsed().as_secs_f64();
    let results = runs
        .into_iter()
        .map(|run| {
            let name = run.controller.clone();
            run.completed()
                .with_context(|| format!("controller `{name}` on the {} plant", args.plant))
        })
        .collect::<Result<Vec<Run>>>()?;
    let bounds = study::model_bounds(&scenario)?;
    let theorem = study::theorem_report(&scenario, &bounds);
    let rates = if args.sampling_study {
        Some(study::sampling_study(&scenario, &RATES_HZ, args.plant)?)
    } else {
        None
    };
    if let Some(dir) = &args.csv {
        for r in &results {
            write_csv(dir, r)?;
        }
    }
    if args.json {
        let json = serde_json::json!({
            "scenario": scenario.name,
            "scenario_file": scenario.path.display().to_string(),
            "plant": args.plant.name(),
            "controllers": results.iter().map(|r| serde_json::json!({
                "name": r.controller,
                "sliding_variable": r.sliding_symbol,
                "rmse_deg": r.metrics.rmse_deg,
                "max_abs_e_after_deg": r.metrics.max_abs_e_after_deg,
                "transient_end_s": r.metrics.transient_end,
                "max_abs_tau": r.metrics.max_abs_tau,
                "rms_tau": r.metrics.rms_tau,
                "torque_tv_per_s": r.metrics.torque_tv_per_s,
                "reach_time_s": r.metrics.reach_time_s,
                "reach_band": r.metrics.reach_band,
                "wall_s": r.wall_s,
            })).collect::<Vec<_>>(),
            "study_wall_s": study_wall_s,
            "theorem": theorem,
            "paper_table_i": PAPER_TABLE_I.iter().map(|(name, v)| serde_json::json!({"name": name, "rmse_deg": v})).collect::<Vec<_>>(),
            "sampling_study": rates,
            "warnings": scenario.warnings,
        });
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_report(
            &scenario,
            args.plant,
            &results,
            theorem.as_ref(),
            rates.as_deref(),
        );
    }
    Ok(())
}

fn print_report(
    scenario: &Scenario,
    plant: PlantKind,
    results: &[Run],
    theorem: Option<&TheoremReport>,
    rates: Option<&[RateResult]>,
) {
    println!(
        "Scenario `{}` ({}), plant: {plant}",
        scenario.name,
        scenario.path.display()
    );
    println!(
        "  {} s, control {} kHz, plant step {} us, saturation {}",
        scenario.config.duration,
        1e-3 / scenario.config.control_period,
        plant.step(&scenario.plants) * 1e6,
        if scenario.config.saturation.is_some() {
            "on"
        } else {
            "off"
        }
    );
    for w in &scenario.warnings {
        println!("  warning: {w}");
    }
    println!("\nTable I: position-tracking RMSE, degrees (this model | the paper)");
    print!("{:<6}", "joint");
    for r in results {
        print!(" | {:>20}", r.controller);
    }
    println!();
    let n = scenario.model.dof();
    for i in 0..n {
        print!("{:<6}", format!("e{}", i + 1));
        for r in results {
            let paper = PAPER_TABLE_I
                .iter()
                .find(|(name, _)| *name == r.controller)
                .and_then(|(_, v)| v.get(i));
            match paper {
                Some(p) => print!(" | {:>9.4} | {:>8.4}", r.metrics.rmse_deg[i], p),
                None => print!(" | {:>9.4} | {:>8}", r.metrics.rmse_deg[i], "-"),
            }
        }
        println!();
    }
    println!("\nPer joint, every controller:");
    for r in results {
        let m = &r.metrics;
        let fmt = |v: &[f64], p: usize| {
            v.iter()
                .map(|x| format!("{x:.p$}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "  {} (sliding variable {}):",
            r.controller, r.sliding_symbol
        );
        println!(
            "    max |e| after {} s, deg  : [{}]",
            m.transient_end,
            fmt(&m.max_abs_e_after_deg, 4)
        );
        println!("    RMS torque, N m          : [{}]", fmt(&m.rms_tau, 3));
        println!(
            "    peak |torque|, N m       : [{}]",
            fmt(&m.max_abs_tau, 3)
        );
        println!(
            "    torque TV per s, N m/s   : [{}]",
            fmt(&m.torque_tv_per_s, 1)
        );
        match m.reach_time_s {
            Some(t) => println!(
                "    reaching time, ||{}|| <= {}: {t:.4} s",
                r.sliding_symbol, m.reach_band
            ),
            None => println!(
                "    reaching time, ||{}|| <= {}: not reached",
                r.sliding_symbol, m.reach_band
            ),
        }
        println!("    wall time                : {:.3} s", r.wall_s);
    }
    if let Some(th) = theorem {
        let f = &th.figures;
        let b = &th.inputs.bounds;
        println!("\nTheorem 3.1 (proposed law):");
        println!(
            "  model bounds: lambda_h = {:.4} kg m^2, lambda_H = {:.4} kg m^2, k_c = {:.4}, k_g = {:.3} N m, lambda_max(D) = {}",
            b.lambda_h, b.lambda_big_h, b.k_c, b.k_g, th.inputs.d_max
        );
        println!(
            "  trajectory: v_max = {:.4} rad/s, a_max = {:.4} rad/s^2; ||s(t0)|| = {:.4} rad/s; p_max = {:.3} N m",
            th.inputs.v_max,
            th.inputs.a_max,
            th.inputs.s0.iter().map(|x| x * x).sum::<f64>().sqrt(),
            th.inputs.p_max
        );
        println!(
            "  (18) s_max = {:.4}, (20) e_max = {:.4}, (21) de_max = {:.4}",
            f.s_max, f.e_max, f.de_max
        );
        println!(
            "  (22) tau_a,max = {:.2} N m, (23) alpha_max = {:.2} N m",
            f.tau_a_max, f.alpha_max
        );
        println!(
            "  (12) k_v = {} {} alpha_max e^(lambda_s/2e) = {:.2}: condition {}",
            f.k_v,
            if f.condition_12 { ">" } else { "<=" },
            f.k_v_required,
            if f.condition_12 { "holds" } else { "FAILS" }
        );
        match (f.t_s2, f.t_max) {
            (Some(t2), Some(tm)) => println!(
                "  (35) T_s1 = {:.3} s, (41) T_s2 = {:.4} s, (13) T_max = {:.3} s",
                f.t_s1, t2, tm
            ),
            _ => println!(
                "  (35) T_s1 = {:.3} s; T_s2 and T_max do not exist since (12) fails",
                f.t_s1
            ),
        }
        if let Some(r) = results.iter().find(|r| r.controller == "proposed") {
            match r.metrics.reach_time_s {
                Some(t) => println!(
                    "  measured reaching time (||s|| <= {}): {t:.4} s",
                    r.metrics.reach_band
                ),
                None => println!("  measured: ||s|| did not settle in the band"),
            }
        }
    }
    if let Some(rates) = rates {
        println!("\nSampling-rate study (RMSE per joint, degrees):");
        for r in rates {
            match (&r.rmse_deg, r.diverged_at_s) {
                (Some(v), _) => println!(
                    "  {:<16} {:>5} kHz: stable,   RMSE [{}]",
                    r.controller,
                    r.control_rate_hz / 1e3,
                    v.iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                (None, Some(t)) => println!(
                    "  {:<16} {:>5} kHz: DIVERGED at t = {t:.4} s",
                    r.controller,
                    r.control_rate_hz / 1e3
                ),
                (None, None) => println!(
                    "  {:<16} {:>5} kHz: failed",
                    r.controller,
                    r.control_rate_hz / 1e3
                ),
            }
        }
    }
}

/// Writes one controller's recording as CSV, through a temporary file renamed into place.
fn write_csv(dir: &Path, r: &Run) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the CSV folder {}", dir.display()))?;
    let path = dir.join(format!("{}.csv", r.controller));
    let tmp = dir.join(format!(".{}.csv.tmp", r.controller));
    let rec = &r.recording;
    let n = rec.n;
    let write = || -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        let mut header = vec!["t".to_string()];
        for name in ["q", "q_d", "e", r.sliding_symbol, "tau", "tau_p"] {
            header.extend((1..=n).map(|i| format!("{name}{i}")));
        }
        writeln!(f, "{}", header.join(","))?;
        for k in 0..rec.len() {
            write!(f, "{}", rec.t[k])?;
            for series in [&rec.q, &rec.q_d, &rec.e, &rec.s, &rec.tau, &rec.tau_p] {
                for v in &series[k * n..(k + 1) * n] {
                    write!(f, ",{v}")?;
                }
            }
            writeln!(f)?;
        }
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, &path)
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}
