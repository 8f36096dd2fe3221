//! The benchmark (`study::benchmark`, docs/benchmark.md): every registered law on every robot
//! and protocol of `assets/benchmark/benchmark.toml`, with its starter gains and with gains
//! tuned on a separate tuning protocol, scored and ranked.
//!
//! cargo run --release --bin benchmark -- --out DIR [--quick] [--robots DIR] [--robot NAME]...
//!     [--file BENCHMARK.toml] [--threads N] [--lanes N] [--json] [--allow-long]
//!
//! Writes DIR/leaderboard.json, DIR/leaderboard.md, DIR/ranks.png and .svg (laws x protocols),
//! DIR/robots.png and .svg (laws x robots), DIR/runs/ROBOT/PROTOCOL.csv and .arrow
//! (every run's row, as a sweep writes them) and DIR/tuned/ROBOT/LAW.toml (the tuned gains
//! as a `[[controllers]]` table); DIR must not hold a previous benchmark's leaderboard. Every
//! file is written whole; rerunning gives the same files apart from the `wall_s` key. Ctrl-C
//! stops after the tune or protocol under way, writes the runs and tunes that are whole (no
//! leaderboard), and exits 130.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use study::benchmark::{
    Benchmark, BenchmarkOptions, leaderboard, leaderboard_markdown, run_benchmark,
};

#[derive(Parser)]
#[command(about = "The robust-tracking benchmark: every law x robot x protocol, tuned fairly")]
struct Args {
    /// The output folder (default: `benchmark_<name>`, `_quick` with --quick).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The small version: the robots and protocols marked `quick`, the quick tuning budget.
    #[arg(long)]
    quick: bool,
    /// The folder the public robots were fetched into (scripts/fetch_robots.py).
    #[arg(long, value_name = "DIR", default_value = "robots")]
    robots: PathBuf,
    /// Run only this robot (repeatable).
    #[arg(long, value_name = "NAME")]
    robot: Vec<String>,
    /// The benchmark file.
    #[arg(long, value_name = "FILE")]
    file: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, value_parser = smc_arm::threads_arg)]
    threads: Option<usize>,
    /// Runs advanced together in lock step on the analytic plant, 1 to 8 (the numbers are
    /// the same bits either way).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(1..=8))]
    lanes: u8,
    /// Print only the leaderboard's JSON.
    #[arg(long)]
    json: bool,
    /// Run even when a sweep's estimated work is beyond the sweep runner's limits.
    #[arg(long)]
    allow_long: bool,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> std::process::ExitCode {
    study::install_interrupt_handler(
        &INTERRUPTED,
        Some(
            "\ninterrupted: finishing the tune or protocol under way (Ctrl-C again to quit at once)",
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

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    study::atomic_file::write_new(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The bundled benchmark file: from the current folder (the repository), else from the
/// source tree this binary was built from.
fn default_file() -> PathBuf {
    let here = PathBuf::from("assets/benchmark/benchmark.toml");
    if here.is_file() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(here)
    }
}

/// Runs the benchmark; `Ok(true)` when an interrupt cut it short.
fn run() -> Result<bool> {
    let args = Args::parse();
    let file = args.file.clone().unwrap_or_else(default_file);
    let mut benchmark = Benchmark::load(&file, &args.robots)?;
    if args.quick {
        benchmark = benchmark.quick();
    }
    benchmark.only_robots(&args.robot)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "benchmark_{}{}",
            benchmark.name,
            if args.quick { "_quick" } else { "" }
        ))
    });
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    for name in [
        "leaderboard.json",
        "leaderboard.md",
        "ranks.png",
        "robots.png",
        "runs",
        "tuned",
    ] {
        if out.join(name).exists() {
            bail!(
                "{} exists: a previous benchmark's output; choose another --out or move it",
                out.join(name).display()
            );
        }
    }
    study::atomic_file::check_writable(&out.join("leaderboard.json"))
        .with_context(|| format!("cannot write into {}", out.display()))?;
    let options = BenchmarkOptions {
        threads: args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1),
        lanes: args.lanes.into(),
        allow_long: args.allow_long,
    };
    let laws = control::Registry::builtin().names();
    if !args.json {
        eprintln!(
            "benchmark `{}`{}: {} robots x {} protocols x {} laws (starter and tuned), {} \
             evaluations per tune, {} threads",
            benchmark.name,
            if benchmark.quick { " (quick)" } else { "" },
            benchmark.robots.len(),
            benchmark.protocols.len(),
            laws.len(),
            benchmark.tuning.evaluations,
            options.threads
        );
    }
    let started = Instant::now();
    let display = smc_arm::progress::Progress::new("steps", args.json);
    let progress = |done: usize, total: usize, what: &str| display.update(done, total, what);
    let result = run_benchmark(&benchmark, &options, &INTERRUPTED, &progress)?;
    display.finish();
    for t in &result.tuned {
        if let Some(config) = &t.config {
            let text = format!(
                "# Tuned by the benchmark `{}` on `{}`: objective {:e} (starter {:e}).\n{}",
                benchmark.name,
                t.robot,
                t.objective,
                t.start_objective,
                study::tune::controllers_table(config)?
            );
            write(
                &out.join("tuned")
                    .join(&t.robot)
                    .join(format!("{}.toml", t.law)),
                text.as_bytes(),
            )?;
        }
    }
    for s in &result.scored {
        let csv = out
            .join("runs")
            .join(&s.robot)
            .join(format!("{}.csv", s.protocol));
        let arrow = study::sweep::rows_arrow(&s.sweep, &s.rows)
            .with_context(|| format!("cannot form the Arrow table of {}", csv.display()))?;
        write(&csv, study::sweep::rows_csv(&s.sweep, &s.rows).as_bytes())?;
        write(&csv.with_extension("arrow"), &arrow)?;
    }
    if result.interrupted || INTERRUPTED.load(Ordering::SeqCst) {
        eprintln!(
            "interrupted after {:.0} s: wrote the {} whole tunes and {} protocols under {}; no \
             leaderboard",
            started.elapsed().as_secs_f64(),
            result.tuned.len(),
            result.scored.len(),
            out.display()
        );
        return Ok(true);
    }
    let board = leaderboard(&benchmark, &result, &laws);
    let json = board.to_json(&benchmark, &result);
    let text = format!("{json:#}\n");
    write(&out.join("leaderboard.json"), text.as_bytes())?;
    write(
        &out.join("leaderboard.md"),
        leaderboard_markdown(&benchmark, &board, &result).as_bytes(),
    )?;
    study::benchmark::benchmark_figures(&benchmark, &board, &out)?;
    if args.json {
        // The JSON is what was asked for: a stdout that cannot take it is an error.
        writeln!(std::io::stdout(), "{text}").context("cannot write the JSON to stdout")?;
    } else {
        eprintln!(
            "wrote {} in {:.0} s; first: {}",
            out.join("leaderboard.md").display(),
            started.elapsed().as_secs_f64(),
            board
                .standings
                .iter()
                .take(3)
                .map(|s| format!("{} ({:.2})", s.law, s.mean_rank))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(false)
}
