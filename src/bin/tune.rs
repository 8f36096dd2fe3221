//! Tunes one law's gains on a scenario (`study::tune`): CMA-ES (or random search) over the
//! gains' boxes, every candidate run in every constraint case through the sweep runner.
//!
//! cargo run --release --bin tune -- assets/tunes/proposed_1khz.toml [--law NAME] [--out DIR]
//!     [--resume] [--json] [--threads N] [--lanes N] [--allow-long]
//!
//! Writes DIR/evaluations.csv and DIR/evaluations.arrow (one row per candidate and case: the
//! tuned coordinates, the objective, the run's status and metrics), DIR/best.toml (the best
//! gains as a scenario `[[controllers]]` table), DIR/convergence.png and .svg, and
//! DIR/summary.json; DIR defaults to `tune_<name>` (`tune_<name>_<law>` with --law) and must
//! not hold a previous tune's files unless --resume. Files are written whole. Ctrl-C stops
//! after the generation under way, keeps every evaluated candidate, writes the files, and exits
//! 130; `--resume` then replays the recorded generations and goes on to the budget (raise
//! `evaluations` in the file to extend a finished tune).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use study::sweep::SweepOptions;
use study::tune::{
    Tune, TuneResult, evaluations_arrow, evaluations_csv, read_evaluations, run_tune,
};

#[derive(Parser)]
#[command(about = "Tune a law's gains on a scenario, every candidate on all cores")]
struct Args {
    /// The tune file (TOML, docs/tuning.md).
    tune: PathBuf,
    /// Tune this law instead of the file's (for a file of `gains = "every"`).
    #[arg(long, value_name = "NAME")]
    law: Option<String>,
    /// The output folder (default: `tune_<name>`, or `tune_<name>_<law>` with --law).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Continue the tune recorded in the output folder.
    #[arg(long)]
    resume: bool,
    /// Print only the JSON summary.
    #[arg(long)]
    json: bool,
    /// Worker threads (default: every core).
    #[arg(long, value_parser = smc_arm::threads_arg)]
    threads: Option<usize>,
    /// Runs advanced together in lock step on the analytic plant, 1 to 8 (1: each run alone).
    /// The evaluations are the same bits either way; only the speed changes.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(1..=8))]
    lanes: u8,
    /// Run even when a generation's estimated work is beyond the sweep runner's limits.
    #[arg(long)]
    allow_long: bool,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

const OUTPUTS: [&str; 6] = [
    "evaluations.csv",
    "evaluations.arrow",
    "best.toml",
    "convergence.png",
    "convergence.svg",
    "summary.json",
];

fn main() -> std::process::ExitCode {
    study::install_interrupt_handler(
        &INTERRUPTED,
        Some(
            "\ninterrupted: finishing, keeping every evaluated candidate (Ctrl-C again to quit at once)",
        ),
    );
    let result = run();
    let cut = matches!(result, Ok(true));
    let code = study::exit_code(result.map(|_| ()));
    if cut {
        return std::process::ExitCode::from(130);
    }
    code
}

/// Writes a file whole; a resumed tune replaces its own files, a new one replaces none.
fn write(path: &Path, bytes: &[u8], replace: bool) -> Result<()> {
    if replace {
        study::atomic_file::write_replacing(path, bytes)
    } else {
        study::atomic_file::write_new(path, bytes)
    }
    .with_context(|| format!("cannot write {}", path.display()))
}

/// Runs the tune; `Ok(true)` when an interrupt cut it short.
fn run() -> Result<bool> {
    let args = Args::parse();
    let tune = Tune::load_for(&args.tune, args.law.as_deref())?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(match &args.law {
            Some(law) => format!("tune_{}_{law}", tune.name),
            None => format!("tune_{}", tune.name),
        })
    });
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let recorded = out.join(OUTPUTS[0]);
    // Checked before the tune, so that no work is lost to a folder that cannot take it.
    let previous = if args.resume && recorded.exists() {
        let text = std::fs::read_to_string(&recorded)
            .with_context(|| format!("--resume: cannot read {}", recorded.display()))?;
        read_evaluations(&tune, &text)
            .map_err(|e| anyhow::anyhow!("--resume: {}: {e}", recorded.display()))?
    } else {
        if !args.resume {
            for name in OUTPUTS {
                let path = out.join(name);
                if path.exists() {
                    bail!(
                        "{} exists: a previous tune's output; pass --resume to continue it, or \
                         choose another --out",
                        path.display()
                    );
                }
            }
        }
        Vec::new()
    };
    study::atomic_file::check_writable(&out.join(OUTPUTS[5]))
        .with_context(|| format!("cannot write into {}", out.display()))?;
    let options = SweepOptions {
        threads: args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1),
        lanes: args.lanes as usize,
        allow_long: args.allow_long,
        ..SweepOptions::default()
    };
    let quiet = args.json;
    if !quiet {
        let gains: Vec<String> = tune.gains.iter().map(|g| g.column()).collect();
        eprintln!(
            "tune `{}`: law `{}`, {} coordinates ({}), {} case(s), {:?}, {} evaluations, seed {}{}",
            tune.name,
            tune.start.name(),
            tune.dimension(),
            gains.join(", "),
            tune.cases.len(),
            tune.optimiser,
            tune.evaluations,
            tune.seed,
            if previous.is_empty() {
                String::new()
            } else {
                format!(", {} recorded", previous.len())
            }
        );
    }
    let started = Instant::now();
    let display = smc_arm::progress::Progress::new("evaluations", quiet);
    let progress = |done: usize, budget: usize, best: f64| {
        display.update(done, budget, &format!("best {best:.4e}"));
    };
    let result = run_tune(&tune, &options, &previous, &INTERRUPTED, &progress)?;
    display.finish();
    let wall = started.elapsed().as_secs_f64();
    let replace = args.resume;
    let arrow = evaluations_arrow(&tune, &result.evaluations)?;
    write(
        &out.join(OUTPUTS[0]),
        evaluations_csv(&tune, &result.evaluations).as_bytes(),
        replace,
    )?;
    write(&out.join(OUTPUTS[1]), &arrow, replace)?;
    let best = result.best.map(|k| &result.evaluations[k]);
    if let Some(config) = best.and_then(|b| b.config.as_ref()) {
        let best = best.map_or(f64::NAN, |b| b.objective);
        let feasible = result.best.is_some_and(|k| result.evaluations[k].feasible);
        let table = format!(
            "# Tuned by `{}` ({}): objective {best:e}{}.\n{}",
            tune.name,
            tune.path.display(),
            if feasible {
                ""
            } else {
                "; NOT FEASIBLE: some case did not complete"
            },
            study::tune::controllers_table(config)?
        );
        write(&out.join(OUTPUTS[2]), table.as_bytes(), replace)?;
    }
    // Checked absent at the start unless resuming; the figure writer replaces whole files.
    let figure = study::figure::tune_figure(&tune, &result);
    study::figure::write_figure(&figure, &out, "convergence")?;
    let summary = summary(&tune, &result, wall);
    let text = serde_json::to_string_pretty(&summary)?;
    write(&out.join(OUTPUTS[5]), text.as_bytes(), replace)?;
    if args.json {
        // The JSON is what was asked for: a stdout that cannot take it is an error.
        writeln!(std::io::stdout(), "{text}").context("cannot write the JSON to stdout")?;
    } else {
        match best {
            Some(best) => eprintln!(
                "best: evaluation {}, objective {:e}{}; wrote {}",
                best.index,
                best.objective,
                if best.feasible {
                    ""
                } else {
                    " (no candidate completed every case: the best constraint violation)"
                },
                out.display()
            ),
            None => eprintln!("no candidate was evaluated; wrote {}", out.display()),
        }
    }
    Ok(result.interrupted
        || INTERRUPTED.load(Ordering::SeqCst) && result.evaluations.len() < tune.evaluations)
}

fn summary(tune: &Tune, result: &TuneResult, wall: f64) -> serde_json::Value {
    let record = |e: &study::tune::Evaluation| {
        serde_json::json!({
            "gains": e.config,
            "objective": e.objective,
            "feasible": e.feasible,
            "metrics": e.rows.iter().map(|r| serde_json::json!({
                "status": r.status,
                "rmse": r.rmse,
                "max_e_after": r.max_e_after,
                "rms_tau": r.rms_tau,
                "max_tau": r.max_tau,
                "tv_tau": r.tv_tau,
            })).collect::<Vec<_>>(),
        })
    };
    let best = result.best.map(|k| {
        let mut best = record(&result.evaluations[k]);
        best["evaluation"] = serde_json::json!(k);
        best
    });
    let convergence: Vec<f64> = result
        .evaluations
        .iter()
        .scan(f64::INFINITY, |best, e| {
            *best = best.min(e.objective);
            Some(*best)
        })
        .collect();
    let cases: Vec<serde_json::Map<String, serde_json::Value>> = tune
        .cases
        .iter()
        .map(|settings| {
            settings
                .iter()
                .map(|(k, v)| (k.clone(), serde_json::json!(v)))
                .collect()
        })
        .collect();
    serde_json::json!({
        "name": tune.name,
        "tune_file": tune.path.display().to_string(),
        "gains_tuned": tune.gains.iter().map(|g| g.column()).collect::<Vec<_>>(),
        "cases": cases,
        "law": tune.start.name(),
        "optimiser": format!("{:?}", tune.optimiser).to_lowercase(),
        "seed": tune.seed,
        "evaluations": result.evaluations.len(),
        "budget": tune.evaluations,
        "interrupted": result.interrupted,
        "wall_s": wall,
        "start": record(&result.start),
        "best": best,
        "best_by_evaluation": convergence,
    })
}
