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
//! `sweep_<name>` in the current folder. Every row carries the sweep's fingerprint, and
//! `--resume` and `--merge` refuse rows of another sweep, unknown cases or statuses, duplicates
//! and cut files before anything runs. While it runs, the output is locked (a second sweep into
//! the folder is refused) and each row is appended to DIR/results.journal.csv as its run ends,
//! so that even a SIGKILL loses only the runs under way. Files are written whole (nothing
//! half-written on any stop). Ctrl-C stops taking runs, keeps every completed row, writes the
//! files, and exits 130; `--resume` then runs only what is missing (and, on a complete file,
//! only redraws).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use study::output_lock::OutputLock;
use study::sweep::{
    Sweep, SweepOptions, SweepRow, header_line, merge_rows, read_rows, row_line, rows_arrow,
    rows_csv, summary_json, whole_lines,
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
    #[arg(long, value_parser = smc_arm::threads_arg, conflicts_with = "merge")]
    threads: Option<usize>,
    /// Runs advanced together in lock step on the analytic plant, 1 to 8 (1: each run alone).
    /// The rows are the same bits either way; only the speed changes.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(1..=8), conflicts_with = "merge")]
    lanes: u8,
    /// Run only shard K of N (1-based): the cases c with c mod N = K - 1.
    #[arg(long, value_name = "K/N", value_parser = shard, conflicts_with = "merge")]
    shard: Option<(usize, usize)>,
    /// Keep the rows already in the output file (and its journal, when a run was killed) and
    /// run only the missing ones.
    #[arg(long, conflicts_with = "merge")]
    resume: bool,
    /// Run even when the estimated work is beyond 6e8 joint steps (plant steps weighted by their cost at the model's joint count: 2e8 steps of a 3-joint arm, 1.2e6 of a 60-joint chain).
    #[arg(long, conflicts_with = "merge")]
    allow_long: bool,
    /// Write the sweep's figures (PNG and SVG) to DIR once every run is in (not with --shard:
    /// give it to the --merge that joins the shards).
    #[arg(long, value_name = "DIR", conflicts_with = "shard")]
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
    // 130 (the shell's code for SIGINT) only when the interrupt cut the sweep short: one that
    // arrives after every run is in changes nothing, and the files are whole.
    match run() {
        Ok(Whole::No) if INTERRUPTED.load(Ordering::SeqCst) => std::process::ExitCode::from(130),
        result => study::exit_code(result.map(|_| ())),
    }
}

/// Whether the run left every row of its file in (a merge of every shard, or a sweep or shard
/// with no run missing).
enum Whole {
    Yes,
    No,
}

/// Writes the rows as `<csv>` and as the Arrow IPC file beside it (`.arrow`), as one set (a
/// failure replaces neither); returns the Arrow file's path.
fn write_rows(sweep: &Sweep, csv: &Path, rows: &[SweepRow]) -> Result<PathBuf> {
    let arrow = csv.with_extension("arrow");
    let bytes = rows_arrow(sweep, rows)
        .with_context(|| format!("cannot form the Arrow table {}", arrow.display()))?;
    let text = rows_csv(sweep, rows);
    study::atomic_file::write_set_replacing(&[(csv, text.as_bytes()), (&arrow, &bytes)])
        .with_context(|| format!("cannot write {} and {}", csv.display(), arrow.display()))?;
    Ok(arrow)
}

/// Writes the summary and, when asked, the figures of a whole sweep.
fn write_summary(
    sweep: &Sweep,
    rows: &[SweepRow],
    summary: &Path,
    figures: Option<&Path>,
) -> Result<()> {
    study::atomic_file::write_replacing(
        summary,
        format!("{:#}\n", summary_json(sweep, rows)).as_bytes(),
    )
    .with_context(|| format!("cannot write {}", summary.display()))?;
    smc_arm::notice!("wrote {}", summary.display());
    if let Some(dir) = figures {
        for path in study::figure::sweep_figures(sweep, rows, dir)? {
            smc_arm::notice!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Reads a results file of `sweep` (every check of [`read_rows`]); `what` names the option it
/// came from in errors.
fn read_file(sweep: &Sweep, path: &Path, what: &str) -> Result<Vec<SweepRow>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{what}: cannot read {}", path.display()))?;
    read_rows(sweep, &text).map_err(|e| anyhow::anyhow!("{what}: {}: {e}", path.display()))
}

/// Refuses rows that are not of shard `shard` of `shards` (a file of another shard).
fn check_shard(rows: &[SweepRow], (shard, shards): (usize, usize), path: &Path) -> Result<()> {
    if let Some(r) = rows.iter().find(|r| r.case % shards != shard) {
        bail!(
            "--resume: {}: a row of case {}, which is not in shard {}/{shards}",
            path.display(),
            r.case,
            shard + 1
        );
    }
    Ok(())
}

/// The rows of the journal at `path`, if there is one (a run was killed or stopped before it
/// wrote its results file), and the length of its whole lines: a last line cut by a kill is
/// dropped, with a notice.
fn read_journal(sweep: &Sweep, path: &Path) -> Result<(Vec<SweepRow>, Option<u64>)> {
    if !path.exists() {
        return Ok((Vec::new(), None));
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--resume: cannot read {}", path.display()))?;
    let (whole, cut) = whole_lines(&text);
    if cut {
        smc_arm::notice!(
            "{}: dropped its last line, cut by a run that was killed while writing it",
            path.display()
        );
    }
    let rows = if whole.is_empty() {
        Vec::new()
    } else {
        read_rows(sweep, whole).map_err(|e| anyhow::anyhow!("--resume: {}: {e}", path.display()))?
    };
    Ok((rows, Some(whole.len() as u64)))
}

/// The journal: the rows of the runs done since the results file was last written, appended
/// whole as each run ends, so that a run killed at any moment loses only the runs under way.
/// Opened for appending once the run is sure to start: a new one gets the header; an existing
/// one is cut back to `whole` bytes (its whole lines, [`read_journal`]) and appended to.
fn open_journal(sweep: &Sweep, path: &Path, whole: Option<u64>) -> Result<std::fs::File> {
    use std::io::Write;
    let context = || format!("cannot write the journal {}", path.display());
    let mut file = match whole {
        None => std::fs::File::create_new(path).with_context(context)?,
        Some(len) => {
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(path)
                .with_context(context)?;
            file.set_len(len).with_context(context)?;
            file
        }
    };
    if whole.unwrap_or(0) == 0 {
        file.write_all(header_line(sweep).as_bytes())
            .with_context(context)?;
    }
    file.sync_all().with_context(context)?;
    Ok(file)
}

/// `--merge`: the parts joined into the file the unsharded run writes, and its summary.
fn merge(args: &Args, sweep: &Sweep, whole: &Path, summary: &Path) -> Result<Whole> {
    let _lock =
        OutputLock::acquire(whole).with_context(|| format!("--merge: {}", whole.display()))?;
    let canonical = |p: &Path| std::fs::canonicalize(p).ok();
    if whole.exists() && !args.merge.iter().any(|p| canonical(p) == canonical(whole)) {
        bail!(
            "--merge: {} exists and is not one of the parts: remove it, or choose another --out",
            whole.display()
        );
    }
    let mut parts = Vec::new();
    for part in &args.merge {
        parts.push(read_file(sweep, part, "--merge")?);
    }
    let rows = merge_rows(sweep, parts).map_err(|e| anyhow::anyhow!("--merge: {e}"))?;
    let arrow = write_rows(sweep, whole, &rows)?;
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
    write_summary(sweep, &rows, summary, args.figures.as_deref())?;
    Ok(Whole::Yes)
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
        return merge(&args, &sweep, &whole, &summary);
    }
    let (shard, shards) = args.shard.unwrap_or((0, 1));
    let file = if shards > 1 {
        out.join(format!("results-{}-of-{shards}.csv", shard + 1))
    } else {
        whole.clone()
    };
    let journal_path = file.with_extension("journal.csv");
    // Checked before the run: a typo in --out costs nothing.
    study::atomic_file::check_writable(&file)
        .with_context(|| format!("cannot write {}", file.display()))?;
    // Held until the files are written: a second sweep into this folder is refused now, not
    // after its runs.
    let _lock =
        OutputLock::acquire(&file).with_context(|| format!("cannot lock {}", file.display()))?;
    if !args.resume {
        for existing in [&file, &journal_path] {
            if existing.exists() {
                bail!(
                    "{} exists: pass --resume to complete it, or choose another --out",
                    existing.display()
                );
            }
        }
    }
    let previous = if file.exists() {
        read_file(&sweep, &file, "--resume")?
    } else {
        Vec::new()
    };
    check_shard(&previous, (shard, shards), &file)?;
    let (journaled, journal_whole) = read_journal(&sweep, &journal_path)?;
    check_shard(&journaled, (shard, shards), &journal_path)?;
    // The journal's rows that the results file lacks (a run killed before it wrote the file;
    // one killed after has both, equal but for the wall time).
    let written: std::collections::HashSet<(usize, &str)> = previous
        .iter()
        .map(|r| (r.case, r.controller.as_str()))
        .collect();
    let journaled: Vec<SweepRow> = journaled
        .into_iter()
        .filter(|r| !written.contains(&(r.case, r.controller.as_str())))
        .collect();
    let known = merge_rows(&sweep, vec![previous, journaled])
        .map_err(|e| anyhow::anyhow!("--resume: {e}"))?;
    let mut options = SweepOptions {
        shard: (shard, shards),
        done: known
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
    // Planned once, and the work checked before the journal is made: a refused sweep leaves
    // nothing behind that the next run would have to --resume.
    let plan = study::sweep::plan(&sweep, &options)?;
    plan.work().check(options.allow_long)?;
    let journal = open_journal(&sweep, &journal_path, journal_whole)?;
    let fingerprint = sweep.fingerprint();
    eprintln!(
        "sweep `{}` ({}): {} cases x {} controllers on the {} plant{}, {} threads{}",
        sweep.name,
        fingerprint,
        sweep.cases(),
        sweep.laws.len(),
        sweep.plant,
        if shards > 1 {
            format!(", shard {}/{shards}", shard + 1)
        } else {
            String::new()
        },
        options.threads,
        if known.is_empty() {
            String::new()
        } else {
            format!(", {} rows already done", known.len())
        }
    );
    let started = Instant::now();
    let display = smc_arm::progress::Progress::new("runs", false);
    let journal = Mutex::new(journal);
    let journal_error: Mutex<Option<std::io::Error>> = Mutex::new(None);
    let progress = |done: usize, total: usize, rows: &[SweepRow]| {
        use std::io::Write;
        let lines: String = rows.iter().map(|r| row_line(&fingerprint, r)).collect();
        // One write of whole lines per run or batch: a kill cuts at most the last line.
        let appended = match journal.lock() {
            Ok(mut file) => file.write_all(lines.as_bytes()),
            Err(_) => Ok(()),
        };
        if let Err(e) = appended {
            if let Ok(mut slot) = journal_error.lock() {
                slot.get_or_insert(e);
            }
            // Stop taking runs: their rows could not be kept if the process died.
            INTERRUPTED.store(true, Ordering::SeqCst);
        }
        display.update(done, total, "");
    };
    let rows = study::sweep::run_plan(&sweep, &plan, options.threads, &INTERRUPTED, &progress);
    display.finish();
    let new = rows.len();
    let rows = merge_rows(&sweep, vec![known, rows]).map_err(|e| anyhow::anyhow!("{e}"))?;
    let arrow = write_rows(&sweep, &file, &rows)?;
    // Every journaled row is in the file now.
    drop(journal);
    std::fs::remove_file(&journal_path)
        .with_context(|| format!("cannot remove the journal {}", journal_path.display()))?;
    let stable = rows.iter().filter(|r| r.status == "complete").count();
    smc_arm::notice!(
        "wrote {} and {} ({} rows, {new} new, {stable} complete) in {:.1} s",
        file.display(),
        arrow.display(),
        rows.len(),
        started.elapsed().as_secs_f64()
    );
    if let Some(e) = journal_error
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
    {
        bail!(
            "stopped taking runs: cannot append to the journal {}: {e}; the rows done are in {}, run again with --resume for the rest",
            journal_path.display(),
            file.display()
        );
    }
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
