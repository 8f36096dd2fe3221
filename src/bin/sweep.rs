//! Parameter sweeps and Monte Carlo studies (`study::sweep`): every case x controller of a
//! sweep file on all cores, one row each, as CSV and Arrow IPC, a JSON summary per axis, and
//! figures.
//!
//! cargo run --release --bin sweep -- assets/sweeps/rate_and_gain.toml [--out DIR]
//!     [--figures DIR] [--threads N] [--lanes N] [--shard K/N] [--resume] [--allow-long]
//! cargo run --release --bin sweep -- SWEEP.toml --merge part1.csv part2.csv ... [--out DIR]
//!     [--figures DIR]
//!
//! Writes DIR/results.csv and DIR/results.arrow (DIR/results-K-of-N.* for a shard) and, for a
//! whole sweep, DIR/summary.json and, with --figures, the figures; DIR defaults to
//! `sweep_<name>` in the current folder. Files are written whole (nothing half-written on any
//! stop). Ctrl-C stops taking runs, keeps every completed row, writes the files, and exits 130;
//! `--resume` then runs only what is missing (and, on a complete file, only redraws).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use study::sweep::{
    Sweep, SweepOptions, SweepRow, merge_rows, read_rows, rows_arrow, rows_csv, summary_json,
};

#[derive(Parser)]
#[command(about = "Run a parameter sweep or Monte Carlo study on all cores")]
struct Args {
    /// The sweep file (TOML).
    sweep: PathBuf,
    /// The output folder (default: `sweep_<name>` in the current folder).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, value_parser = smc_arm::threads_arg)]
    threads: Option<usize>,
    /// Runs advanced together in lock step on the analytic plant, 1 to 8 (1: each run alone).
    /// The rows are the same bits either way; only the speed changes.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(1..=8))]
    lanes: u8,
    /// Run only shard K of N (1-based): the cases c with c mod N = K - 1.
    #[arg(long, value_name = "K/N", value_parser = shard)]
    shard: Option<(usize, usize)>,
    /// Keep the rows already in the output file and run only the missing ones.
    #[arg(long)]
    resume: bool,
    /// Run even when the estimated work is beyond 6e8 joint steps (plant steps x joints: 2e8 steps of a 3-joint arm).
    #[arg(long)]
    allow_long: bool,
    /// Write the sweep's figures (PNG and SVG) to DIR once every run is in.
    #[arg(long, value_name = "DIR")]
    figures: Option<PathBuf>,
    /// Join shard files (or any parts) into the file the unsharded run writes, and its summary.
    #[arg(long, num_args = 1.., value_name = "PART.csv")]
    merge: Vec<PathBuf>,
}

fn shard(text: &str) -> Result<(usize, usize), String> {
    let parsed = text.split_once('/').and_then(|(k, n)| {
        Some((
            k.trim().parse::<usize>().ok()?,
            n.trim().parse::<usize>().ok()?,
        ))
    });
    match parsed {
        Some((k, n)) if n >= 1 && (1..=n).contains(&k) => Ok((k - 1, n)),
        _ => Err(format!("`{text}`: expected K/N with 1 <= K <= N")),
    }
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> std::process::ExitCode {
    study::install_interrupt_handler(
        &INTERRUPTED,
        Some(
            "\ninterrupted: finishing, keeping every completed row (Ctrl-C again to quit at once)",
        ),
    );
    let result = run();
    // 130 (the shell's code for SIGINT) only when the interrupt cut the sweep short: one that
    // arrives after every run is in changes nothing, and the files are whole.
    let whole = matches!(result, Ok(Whole::Yes));
    let code = study::exit_code(result.map(|_| ()));
    if INTERRUPTED.load(Ordering::SeqCst) && !whole {
        return std::process::ExitCode::from(130);
    }
    code
}

/// Whether the run left every row of its file in (a merge of every shard, or a sweep or shard
/// with no run missing).
enum Whole {
    Yes,
    No,
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    study::atomic_file::write_replacing(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes the rows as `<csv>` and as the Arrow IPC file beside it (`.arrow`); returns its path.
fn write_rows(sweep: &Sweep, csv: &Path, rows: &[SweepRow]) -> Result<PathBuf> {
    let arrow = csv.with_extension("arrow");
    let bytes = rows_arrow(sweep, rows)
        .with_context(|| format!("cannot form the Arrow table {}", arrow.display()))?;
    write(csv, rows_csv(sweep, rows).as_bytes())?;
    write(&arrow, &bytes)?;
    Ok(arrow)
}

/// Writes the summary and, when asked, the figures of a whole sweep.
fn write_summary(
    sweep: &Sweep,
    rows: &[SweepRow],
    summary: &Path,
    figures: Option<&Path>,
) -> Result<()> {
    write(
        summary,
        format!("{:#}\n", summary_json(sweep, rows)).as_bytes(),
    )?;
    smc_arm::notice!("wrote {}", summary.display());
    if let Some(dir) = figures {
        for path in study::figure::sweep_figures(sweep, rows, dir)? {
            smc_arm::notice!("wrote {}", path.display());
        }
    }
    Ok(())
}

fn run() -> Result<Whole> {
    let args = Args::parse();
    let sweep = Sweep::load(&args.sweep)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sweep_{}", sweep.name)));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create the folder {}", out.display()))?;
    let whole = out.join("results.csv");
    let summary = out.join("summary.json");
    if let Some(dir) = &args.figures {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--figures: cannot create the folder {}", dir.display()))?;
        study::atomic_file::check_writable(&dir.join("summary.png"))
            .with_context(|| format!("--figures: cannot write in {}", dir.display()))?;
    }
    if !args.merge.is_empty() {
        let mut parts = Vec::new();
        for part in &args.merge {
            let text = std::fs::read_to_string(part)
                .with_context(|| format!("cannot read {}", part.display()))?;
            parts.push(
                read_rows(&sweep, &text).map_err(|e| anyhow::anyhow!("{}: {e}", part.display()))?,
            );
        }
        let rows = merge_rows(&sweep, parts).map_err(|e| anyhow::anyhow!("--merge: {e}"))?;
        let arrow = write_rows(&sweep, &whole, &rows)?;
        smc_arm::notice!(
            "merged {} rows into {} and {}",
            rows.len(),
            whole.display(),
            arrow.display()
        );
        let expected = sweep.cases() * sweep.laws.len();
        if rows.len() < expected {
            smc_arm::notice!(
                "{} of {expected} runs missing: the summary and figures wait for every shard",
                expected - rows.len()
            );
            return Ok(Whole::No);
        }
        write_summary(&sweep, &rows, &summary, args.figures.as_deref())?;
        return Ok(Whole::Yes);
    }
    let (shard, shards) = args.shard.unwrap_or((0, 1));
    let file = if shards > 1 {
        out.join(format!("results-{}-of-{shards}.csv", shard + 1))
    } else {
        whole.clone()
    };
    // Checked before the run: a typo in --out costs nothing.
    study::atomic_file::check_writable(&file)
        .with_context(|| format!("cannot write {}", file.display()))?;
    let previous: Vec<SweepRow> = if args.resume && file.exists() {
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("--resume: cannot read {}", file.display()))?;
        read_rows(&sweep, &text)
            .map_err(|e| anyhow::anyhow!("--resume: {}: {e}", file.display()))?
    } else {
        if file.exists() && !args.resume {
            bail!(
                "{} exists: pass --resume to complete it, or choose another --out",
                file.display()
            );
        }
        Vec::new()
    };
    let mut options = SweepOptions {
        shard: (shard, shards),
        done: previous
            .iter()
            .map(|r| (r.case, r.controller.clone()))
            .collect(),
        allow_long: args.allow_long,
        lanes: args.lanes.into(),
        ..SweepOptions::default()
    };
    if let Some(t) = args.threads {
        options.threads = t.max(1);
    }
    eprintln!(
        "sweep `{}`: {} cases x {} controllers on the {} plant{}, {} threads{}",
        sweep.name,
        sweep.cases(),
        sweep.laws.len(),
        sweep.plant,
        if shards > 1 {
            format!(", shard {}/{shards}", shard + 1)
        } else {
            String::new()
        },
        options.threads,
        if previous.is_empty() {
            String::new()
        } else {
            format!(", {} rows already done", previous.len())
        }
    );
    let started = Instant::now();
    let display = smc_arm::progress::Progress::new("runs", false);
    let progress = |done: usize, total: usize| display.update(done, total, "");
    let rows = study::sweep::run_sweep(&sweep, &options, &INTERRUPTED, &progress)?;
    display.finish();
    let new = rows.len();
    let rows = merge_rows(&sweep, vec![previous, rows]).map_err(|e| anyhow::anyhow!("{e}"))?;
    let arrow = write_rows(&sweep, &file, &rows)?;
    let stable = rows.iter().filter(|r| r.status == "complete").count();
    smc_arm::notice!(
        "wrote {} and {} ({} rows, {new} new, {stable} complete) in {:.1} s",
        file.display(),
        arrow.display(),
        rows.len(),
        started.elapsed().as_secs_f64()
    );
    let expected = (0..sweep.cases()).filter(|c| c % shards == shard).count() * sweep.laws.len();
    if rows.len() < expected {
        smc_arm::notice!(
            "{} of {expected} runs missing: run again with --resume to complete the file",
            expected - rows.len()
        );
        return Ok(Whole::No);
    }
    if shards == 1 {
        write_summary(&sweep, &rows, &summary, args.figures.as_deref())?;
    }
    Ok(Whole::Yes)
}
