//! The fuzz suite: what a user hands the programs (scenario files, URDF files, controller
//! inputs), mutated from seed inputs by a deterministic mutator, each case under a time limit
//! in a child process, so that a panic, an abort, a stack overflow or a hang is found and
//! named by its case, not suffered.
//!
//! cargo run --release --example fuzz -- [--seconds 60] [--seed 1] [--target all]
//!     [--case-timeout 10] [--out target/fuzz]
//! cargo run --release --example fuzz -- --reproduce urdf --seed 1 --case 1234
//!
//! Targets:
//! - `scenario`: `Scenario::from_toml` on mutated scenario files; a scenario that loads and
//!   whose work estimate passes is run for 10 ms with every controller on the analytic plant.
//! - `urdf`: `Model::from_urdf_str` on mutated URDFs; a model that loads goes through every
//!   model call (kinematics, RNEA, CRBA, forward dynamics, C, energies, the bounds on a small
//!   budget, a locked joint) and one step of the rapier plant.
//! - `controllers`: every law with its default gains on the CRS A465, called with inputs of
//!   mutated lengths and values (NaN, infinities, 1e308, ...).
//! - `sweep`: `Sweep::from_toml` on mutated sweep files (the bundled ones); a sweep that loads
//!   has its first, middle and last cases generated, and, when its runs are at most 20 ms
//!   long, its first case run, written as CSV and Arrow, read back, summarised and drawn.
//!
//! A finding is a panic, a crash, a case over the time limit, or an `Ok` that holds a
//! non-finite number where the contract says finite (a complete run's metrics, a model term of
//! a finite state, a controller's torque). Each case is regenerated from (target, seed, case):
//! the summary prints the command that reproduces it, and its input is written to `--out`.
//! The exit code is non-zero when anything was found.

#![allow(missing_docs)]

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Parser;

// The test robots' helpers unwrap their own fixed texts.
#[allow(clippy::expect_used)]
#[path = "../tests/support/robots.rs"]
mod robots;

#[derive(Parser)]
#[command(
    about = "Fuzz the scenario loader, the URDF loader and model calls, the controllers, the sweep loader, results files, mesh decoders and output paths"
)]
struct Args {
    /// Total time budget, s (split evenly between the targets).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// The seed of the mutator: the same seed gives the same cases.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The target: scenario, urdf, controllers, sweep, results, mesh, outputs or all.
    #[arg(long, default_value = "all")]
    target: String,
    /// Time limit of one case, s.
    #[arg(long, default_value_t = 10.0)]
    case_timeout: f64,
    /// Where reproducers of findings are written.
    #[arg(long, default_value = "target/fuzz")]
    out: PathBuf,
    /// Run one case in this process (with --seed and --case) and print its input.
    #[arg(long, value_name = "TARGET")]
    reproduce: Option<String>,
    /// The case to reproduce.
    #[arg(long, default_value_t = 0)]
    case: u64,
    /// Internal: run cases first.. in this process, reporting each on stdout.
    #[arg(long, hide = true)]
    worker: Option<String>,
    #[arg(long, hide = true, default_value_t = 0)]
    first: u64,
}

const TARGETS: [&str; 7] = [
    "scenario",
    "urdf",
    "controllers",
    "sweep",
    "results",
    "mesh",
    "outputs",
];

fn main() -> std::process::ExitCode {
    match run() {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::FAILURE,
        Err(e) => {
            eprintln!("Error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool> {
    let args = Args::parse();
    if let Some(target) = &args.worker {
        worker(target, args.seed, args.first);
        return Ok(true);
    }
    if let Some(target) = &args.reproduce {
        let input = generate(target, args.seed, args.case)?;
        println!(
            "--- input of {target} case {} (seed {}) ---\n{input}\n---",
            args.case, args.seed
        );
        run_case(target, &input);
        println!("no finding");
        return Ok(true);
    }
    let targets: Vec<&str> = if args.target == "all" {
        TARGETS.to_vec()
    } else if TARGETS.contains(&args.target.as_str()) {
        vec![args.target.as_str()]
    } else {
        bail!(
            "--target {}: expected one of {} or all",
            args.target,
            TARGETS.join(", ")
        );
    };
    if !(args.seconds > 0.0 && args.seconds.is_finite() && args.case_timeout > 0.0) {
        bail!("--seconds and --case-timeout: expected finite values > 0");
    }
    let budget = Duration::from_secs_f64(args.seconds / targets.len() as f64);
    let case_timeout = Duration::from_secs_f64(args.case_timeout);
    let mut clean = true;
    println!(
        "fuzz: seed {}, {:.0} s per target, {:?} per case",
        args.seed,
        budget.as_secs_f64(),
        case_timeout
    );
    for target in targets {
        let report = supervise(target, args.seed, budget, case_timeout)?;
        println!(
            "  {target}: {} cases in {:.1} s, {} finding(s); slowest case {} ({:.0} ms)",
            report.cases,
            report.wall.as_secs_f64(),
            report.findings.len(),
            report.slowest.0,
            report.slowest.1
        );
        for (case, what) in &report.findings {
            clean = false;
            let input = generate(target, args.seed, *case)?;
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("cannot create {}", args.out.display()))?;
            let path = args
                .out
                .join(format!("{target}-seed{}-case{case}.txt", args.seed));
            std::fs::write(&path, &input)
                .with_context(|| format!("cannot write {}", path.display()))?;
            println!(
                "    case {case}: {what}\n      input: {}\n      reproduce: cargo run --release --example fuzz -- --reproduce {target} --seed {} --case {case}",
                path.display(),
                args.seed
            );
        }
    }
    Ok(clean)
}

/// What the cases of one target found.
struct Report {
    cases: u64,
    wall: Duration,
    findings: Vec<(u64, String)>,
    slowest: (u64, f64),
}

/// Runs cases of `target` in child processes for `budget`, each case within `case_timeout`;
/// a child that dies or overruns is a finding at its current case, and a new child goes on
/// from the next case.
fn supervise(target: &str, seed: u64, budget: Duration, case_timeout: Duration) -> Result<Report> {
    let exe = std::env::current_exe().context("cannot find this program's executable")?;
    let started = Instant::now();
    let mut next = 0u64;
    let mut findings = Vec::new();
    // The slowest case that finished: (case, ms).
    let mut slowest = (0u64, 0.0f64);
    while started.elapsed() < budget {
        let mut child = Command::new(&exe)
            .args([
                "--worker",
                target,
                "--seed",
                &seed.to_string(),
                "--first",
                &next.to_string(),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("cannot start a fuzz worker")?;
        let stdout = child.stdout.take().context("no worker stdout")?;
        let stderr = child.stderr.take().context("no worker stderr")?;
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let errors = std::thread::spawn(move || {
            let mut text = String::new();
            for line in BufReader::new(stderr)
                .lines()
                .map_while(Result::ok)
                .take(20)
            {
                text.push_str(&line);
                text.push('\n');
            }
            text
        });
        // The case under way, and whether it finished.
        let mut current: Option<u64> = None;
        let outcome = loop {
            if started.elapsed() >= budget && current.is_none() {
                break None;
            }
            match rx.recv_timeout(case_timeout) {
                Ok(line) => {
                    if let Some(k) = line.strip_prefix("start ") {
                        current = k.parse().ok();
                    } else if let Some(rest) = line.strip_prefix("done ") {
                        let mut fields = rest.split(' ');
                        let case = fields.next().and_then(|k| k.parse::<u64>().ok());
                        let ms = fields.next().and_then(|m| m.parse::<f64>().ok());
                        if let (Some(case), Some(ms)) = (case, ms)
                            && ms > slowest.1
                        {
                            slowest = (case, ms);
                        }
                        next = case.unwrap_or(next) + 1;
                        current = None;
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    break Some(format!("no answer within {case_timeout:?} (a hang)"));
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    break Some("the worker died".to_string());
                }
            }
        };
        let _ = child.kill();
        let status = child.wait().ok();
        let stderr_text = errors.join().unwrap_or_default();
        match (outcome, current) {
            (Some(what), Some(case)) => {
                let detail = status.map(|s| format!(" ({s})")).unwrap_or_default();
                let first_line = stderr_text
                    .lines()
                    .find(|l| {
                        l.contains("panicked") || l.contains("error") || l.contains("overflow")
                    })
                    .unwrap_or("")
                    .trim()
                    .to_string();
                findings.push((case, format!("{what}{detail} {first_line}")));
                next = case + 1;
            }
            (Some(what), None) => {
                bail!("the {target} worker stopped between cases: {what}\n{stderr_text}")
            }
            (None, _) => break,
        }
    }
    Ok(Report {
        cases: next,
        wall: started.elapsed(),
        findings,
        slowest,
    })
}

/// A worker: runs cases from `first` on, printing `start K` and `done K` around each, until
/// the supervisor kills it.
fn worker(target: &str, seed: u64, first: u64) {
    let mut out = std::io::stdout();
    for case in first.. {
        let Ok(input) = generate(target, seed, case) else {
            return;
        };
        if writeln!(out, "start {case}")
            .and_then(|()| out.flush())
            .is_err()
        {
            return;
        }
        let started = Instant::now();
        run_case(target, &input);
        let ms = started.elapsed().as_secs_f64() * 1e3;
        if writeln!(out, "done {case} {ms:.1}")
            .and_then(|()| out.flush())
            .is_err()
        {
            return;
        }
    }
}

// ---- Inputs -------------------------------------------------------------------------------

/// SplitMix64: a small, well-mixed, seedable generator (the cases must not depend on any
/// crate's version).
struct Rng(u64);

impl Rng {
    fn new(seed: u64, target: &str, case: u64) -> Self {
        let t = target.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let mut r = Rng(seed ^ t.rotate_left(17) ^ case.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Values that break careless numeric code.
const NUMBERS: [&str; 22] = [
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "0.5",
    "1e308",
    "-1e308",
    "1e-300",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1e9",
    "1e200",
    "-1e200",
    "18446744073709551616",
    "3.0e-7",
    "1e6",
    "1e3",
    "",
];

/// Bytes that matter to TOML or XML.
const SPECIALS: [&str; 16] = [
    "<", ">", "\"", "'", "[", "]", "=", "\n", "{", "}", "/", "&", "\u{0}", "é", "[[", "<!--",
];

/// The input of `case` of `target`: a seed input with 1-4 mutations.
fn generate(target: &str, seed: u64, case: u64) -> Result<String> {
    // A worker runs one target: its seeds are made once (the results target's run a sweep).
    static SEEDS: std::sync::OnceLock<(String, Vec<String>)> = std::sync::OnceLock::new();
    let seeds = match SEEDS.get() {
        Some((t, seeds)) if t == target => seeds,
        _ => {
            let made = seed_inputs(target)?;
            &SEEDS.get_or_init(|| (target.to_string(), made)).1
        }
    };
    if target == "controllers" {
        // The controller target reads its input as a list of draws.
        let mut rng = Rng::new(seed, target, case);
        return Ok((0..64)
            .map(|_| rng.next().to_string())
            .collect::<Vec<_>>()
            .join(" "));
    }
    let mut rng = Rng::new(seed, target, case);
    let mut text = seeds[rng.below(seeds.len())].clone();
    for _ in 0..1 + rng.below(4) {
        text = mutate(&text, &mut rng);
    }
    Ok(text)
}

fn seed_inputs(target: &str) -> Result<Vec<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf_path = root.join("assets/crs_a465/crs_a465.urdf");
    let read = |p: &Path| {
        std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))
    };
    Ok(match target {
        "scenario" => {
            let paper = read(&root.join("assets/scenarios/paper.toml"))?;
            let model = dynamics::Model::from_urdf_file(&urdf_path)?;
            let starter =
                study::starter_toml(&model, &urdf_path, &study::StarterOptions::default())?;
            vec![paper, starter]
        }
        "urdf" => {
            let crs_a465 = read(&urdf_path)?;
            // Materials with file-less textures, which the loader blanks out before parsing.
            let textured = crs_a465.replace("\"/></material>", "\"/><texture /></material>");
            vec![
                crs_a465,
                textured,
                robots::seven_joint_arm(),
                robots::branching_tree(),
            ]
        }
        "controllers" => vec![String::new()],
        "sweep" => {
            let mut seeds = [
                "rate_and_gain",
                "model_error",
                "payload",
                "noise",
                "monte_carlo",
            ]
            .iter()
            .map(|name| read(&root.join(format!("assets/sweeps/{name}.toml"))))
            .collect::<Result<Vec<_>>>()?;
            // A sweep whose runs are short enough to run in a case: every axis kind, 10 ms.
            seeds.push(
                "name = \"short\"\nscenario = \"../scenarios/paper.toml\"\nseed = 3\nsamples = 2\n\
                 [[grid]]\nkey = \"simulation.duration\"\nvalues = [0.01]\n\
                 [[grid]]\nkey = \"simulation.control_rate\"\nfrom = 5000.0\nto = 20000.0\ncount = 2\nlog = true\n\
                 [[grid]]\nkey = \"controllers.proposed.kv_scale\"\nvalues = [0.5, 1.0]\n\
                 [[random]]\nkey = \"payload.mass\"\nuniform = [0.0, 2.0]\n\
                 [[random]]\nkey = \"model_error.friction\"\nnormal = [0.0, 0.3]\n"
                    .to_string(),
            );
            seeds
        }
        "results" => {
            let sweep = results_sweep();
            let rows = study::sweep::run_sweep(
                sweep,
                &study::sweep::SweepOptions {
                    threads: 1,
                    ..Default::default()
                },
                &std::sync::atomic::AtomicBool::new(false),
                &|_, _, _| {},
            )?;
            let csv = study::sweep::rows_csv(sweep, &rows);
            // Also a journal cut mid-line, as a killed run leaves it.
            let cut = csv[..csv.len() * 2 / 3].to_string();
            vec![csv, cut]
        }
        "mesh" => vec![
            format!("stl\n{STL}"),
            format!("obj\n{OBJ}"),
            format!("dae\n{COLLADA}"),
            format!("gltf\n{GLTF}"),
        ],
        // A path kind and the bytes to write (see outputs_case).
        "outputs" => (0..7)
            .map(|k| format!("{k}\nsome rows,1,2.5\nmore,3,4\n"))
            .collect(),
        other => bail!("unknown target {other}"),
    })
}

/// The results target's sweep: 4 cases of 10 ms, every axis kind. Loaded once per worker
/// (every case reads its input against the same sweep).
fn results_sweep() -> &'static study::sweep::Sweep {
    static SWEEP: std::sync::OnceLock<study::sweep::Sweep> = std::sync::OnceLock::new();
    SWEEP.get_or_init(load_results_sweep)
}

fn load_results_sweep() -> study::sweep::Sweep {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sweeps/fuzz.toml");
    let text = "name = \"results\"\nscenario = \"../scenarios/paper.toml\"\nseed = 3\nsamples = 2\n\
                [[grid]]\nkey = \"simulation.duration\"\nvalues = [0.01]\n\
                [[grid]]\nkey = \"controllers.proposed.kv_scale\"\nvalues = [0.5, 1.0]\n\
                [[random]]\nkey = \"payload.mass\"\nuniform = [0.0, 2.0]\n";
    match study::sweep::Sweep::from_toml(text, &path) {
        Ok(sweep) => sweep,
        Err(e) => panic!("the results target's own sweep does not load: {e}"),
    }
}

const STL: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 1\nvertex 0 1 1\nendloop\nendfacet\nendsolid t\n";
const OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
const COLLADA: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="pos"><float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
<technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
<triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##;
/// One triangle: three f32 positions (36 bytes) in a data URI.
const GLTF: &str = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[{"mesh":0,"translation":[0.5,0,0]}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}"#;

/// One random edit of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let at = |rng: &mut Rng| {
        let mut k = rng.below(text.len() + 1);
        while !text.is_char_boundary(k) {
            k -= 1;
        }
        k
    };
    match rng.below(9) {
        // A number replaced by one of NUMBERS.
        0..=2 => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[rng.below(spans.len())];
            format!(
                "{}{}{}",
                &text[..a],
                NUMBERS[rng.below(NUMBERS.len())],
                &text[b..]
            )
        }
        3 if !lines.is_empty() => {
            let k = rng.below(lines.len());
            let mut l = lines.clone();
            l.remove(k);
            l.join("\n")
        }
        4 if !lines.is_empty() => {
            let k = rng.below(lines.len());
            let mut l = lines.clone();
            l.insert(k, lines[rng.below(lines.len())]);
            l.join("\n")
        }
        5 => {
            let k = at(rng);
            format!(
                "{}{}{}",
                &text[..k],
                SPECIALS[rng.below(SPECIALS.len())],
                &text[k..]
            )
        }
        6 => text[..at(rng)].to_string(),
        // A piece repeated many times (nesting and size bombs).
        7 => {
            let (a, b) = {
                let (x, y) = (at(rng), at(rng));
                (x.min(y), x.max(y))
            };
            let piece = &text[a..b.min(a + 64)];
            let times = [2, 10, 1000, 20_000][rng.below(4)];
            format!("{}{}{}", &text[..a], piece.repeat(times), &text[a..])
        }
        // A word replaced by another word of the text (names that collide, cycles).
        _ => {
            let words: Vec<(usize, usize)> = word_spans(text);
            if words.len() < 2 {
                return text.to_string();
            }
            let (a, b) = words[rng.below(words.len())];
            let (c, d) = words[rng.below(words.len())];
            format!("{}{}{}", &text[..a], &text[c..d], &text[b..])
        }
    }
}

fn spans(
    text: &str,
    inside: impl Fn(char) -> bool,
    starts: impl Fn(char) -> bool,
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        match start {
            None if starts(c) => start = Some(i),
            Some(s) if !inside(c) => {
                out.push((s, i));
                start = if starts(c) { Some(i) } else { None };
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, text.len()));
    }
    out
}

fn number_spans(text: &str) -> Vec<(usize, usize)> {
    spans(
        text,
        |c| c.is_ascii_digit() || ".eE-+".contains(c),
        |c| c.is_ascii_digit() || c == '-',
    )
}

fn word_spans(text: &str) -> Vec<(usize, usize)> {
    spans(
        text,
        |c| c.is_alphanumeric() || c == '_',
        |c| c.is_alphabetic(),
    )
}

// ---- Targets ------------------------------------------------------------------------------

fn run_case(target: &str, input: &str) {
    match target {
        "scenario" => scenario_case(input),
        "urdf" => urdf_case(input),
        "controllers" => controllers_case(input),
        "sweep" => sweep_case(input),
        "results" => results_case(input),
        "mesh" => mesh_case(input),
        "outputs" => outputs_case(input),
        _ => {}
    }
}

/// A results file (or journal) of the results target's sweep, as `--resume` and `--merge`
/// read it: refused with a reason, or rows that write back and read back to themselves.
fn results_case(text: &str) {
    let sweep = results_sweep();
    let (whole, _) = study::sweep::whole_lines(text);
    let _ = study::sweep::read_rows(sweep, whole);
    let Ok(rows) = study::sweep::read_rows(sweep, text) else {
        return;
    };
    assert!(
        rows.len() <= sweep.cases() * sweep.laws.len(),
        "{} rows",
        rows.len()
    );
    let csv = study::sweep::rows_csv(sweep, &rows);
    let back = study::sweep::read_rows(sweep, &csv)
        .unwrap_or_else(|e| panic!("accepted rows, written again, do not read back: {e}"));
    assert_eq!(
        study::sweep::rows_csv(sweep, &back),
        csv,
        "the rows read back to themselves"
    );
    if let Err(e) = study::sweep::merge_rows(sweep, vec![back]) {
        panic!("accepted rows do not merge: {e}");
    }
    let _ = study::sweep::summary_json(sweep, &rows);
    if let Err(e) = study::sweep::rows_arrow(sweep, &rows) {
        panic!("accepted rows do not form an Arrow table: {e}");
    }
}

/// A mesh file: the first line names its format (stl, obj, dae, gltf), the rest is the file.
/// Decoded to a mesh whose every index is in range, or refused with a reason; never a panic,
/// an abort on a huge reservation or a hang. A decoded mesh's solid is integrated too.
fn mesh_case(text: &str) {
    let Some((ext, body)) = text.split_once('\n') else {
        return;
    };
    if !matches!(ext, "stl" | "obj" | "dae" | "gltf") {
        return;
    }
    let path = PathBuf::from(format!("fuzz/mesh.{ext}"));
    let Ok(mesh) = dynamics::mesh_file::decode_mesh(body.as_bytes(), &path) else {
        return;
    };
    let n = mesh.positions.len();
    assert!(
        mesh.indices.iter().flatten().all(|&i| (i as usize) < n),
        "an index beyond the {n} vertices"
    );
    let vertices: Vec<nalgebra::Vector3<f64>> = mesh
        .positions
        .iter()
        .map(|p| nalgebra::Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .collect();
    if let Ok((inertia, _)) = dynamics::mass_properties::solid_mesh(&vertices, &mesh.indices) {
        assert!(
            inertia.mass.is_finite() && inertia.inertia_com.iter().all(|x| x.is_finite()),
            "a solid with non-finite mass properties: {inertia:?}"
        );
    }
}

/// An output path of one kind (the first line: 0 a new file, 1 an existing file, 2 a link to a
/// file, 3 a link into a missing folder, 4 a folder, 5 a FIFO, 6 /dev/null) written with the
/// rest as its bytes, as every program's outputs are: a file holds exactly the bytes and no
/// temporary is left, a link is followed and stays a link, a device stays a device, and a
/// folder or FIFO is refused at once (a FIFO with no reader would block: the case timeout
/// finds that).
fn outputs_case(text: &str) {
    use std::os::unix::fs::FileTypeExt;
    let (kind, bytes) = text.split_once('\n').unwrap_or((text, ""));
    let Ok(kind) = kind.trim().parse::<u8>() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("smc_arm_fuzz_outputs_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let file = dir.join("out.csv");
    let target = dir.join("target.csv");
    let path = match kind {
        0 => file.clone(),
        1 => {
            let _ = std::fs::write(&file, "old");
            file.clone()
        }
        2 => {
            let _ = std::fs::write(&target, "old");
            let _ = std::os::unix::fs::symlink(&target, &file);
            file.clone()
        }
        3 => {
            let _ = std::os::unix::fs::symlink(dir.join("missing/x.csv"), &file);
            file.clone()
        }
        4 => dir.clone(),
        5 => {
            let made = Command::new("mkfifo").arg(&file).status();
            if !made.is_ok_and(|s| s.success()) {
                return;
            }
            file.clone()
        }
        6 => PathBuf::from("/dev/null"),
        _ => return,
    };
    let written = study::atomic_file::write_replacing(&path, bytes.as_bytes());
    match kind {
        0 | 1 => {
            assert!(written.is_ok(), "{written:?}");
            assert_eq!(std::fs::read(&file).ok().as_deref(), Some(bytes.as_bytes()));
        }
        2 => {
            assert!(written.is_ok(), "{written:?}");
            assert_eq!(
                std::fs::read(&target).ok().as_deref(),
                Some(bytes.as_bytes())
            );
            let link = std::fs::symlink_metadata(&file).map(|m| m.file_type().is_symlink());
            assert!(matches!(link, Ok(true)), "the link stays a link");
        }
        3..=5 => assert!(written.is_err(), "kind {kind} was written"),
        _ => {
            assert!(written.is_ok(), "{written:?}");
            let device = std::fs::metadata("/dev/null").map(|m| m.file_type().is_char_device());
            assert!(matches!(device, Ok(true)), "/dev/null stays a device");
        }
    }
    let leftovers = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
                .count()
        })
        .unwrap_or(0);
    assert_eq!(leftovers, 0, "a temporary was left beside the output");
    let _ = std::fs::remove_dir_all(&dir);
}

fn scenario_case(text: &str) {
    // Anchored in assets/scenarios/ so that the seeds' relative URDF paths resolve.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fuzz.toml");
    let Ok(mut scenario) = study::Scenario::from_toml(text, &path) else {
        return;
    };
    if scenario
        .set_duration(scenario.config.duration.min(0.01))
        .is_err()
    {
        return;
    }
    let plant = study::PlantKind::Analytic;
    let work = study::WorkEstimate::new(
        &scenario.config,
        plant,
        &scenario.plants,
        scenario.model.dof(),
        scenario.controllers.len(),
    );
    if work.check(false).is_err() || work.plant_steps > 2e6 {
        return;
    }
    let Ok(runs) = study::run_controllers(
        &scenario,
        &scenario.controllers,
        plant,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    ) else {
        return;
    };
    for run in &runs {
        let report = study::RunReport::of(run, &scenario.model);
        assert!(
            !run.is_complete() || report.non_finite.is_empty(),
            "a complete run with non-finite metrics: {}",
            report.summary()
        );
    }
}

fn sweep_case(text: &str) {
    use study::sweep::{Sweep, SweepOptions};
    // Anchored in assets/sweeps/ so that the seeds' relative scenario paths resolve.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sweeps/fuzz.toml");
    let Ok(sweep) = Sweep::from_toml(text, &path) else {
        return;
    };
    let cases = sweep.cases();
    assert!(
        (1..=study::sweep::MAX_CASES).contains(&cases),
        "{cases} cases"
    );
    for c in [0, cases / 2, cases - 1] {
        let case = sweep.case(c);
        assert_eq!(case.index, c);
        assert_eq!(case.values.len(), sweep.axes.len());
    }
    // Only small sweeps are run: the cases the options select within 2e6 joint steps of work
    // by the sweep's own estimate (every case's settings, as the sweep command checks them),
    // so that a mutated rate or duration is skipped, not reported as a hang.
    let options = SweepOptions {
        threads: 1,
        shard: (0, cases),
        ..SweepOptions::default()
    };
    let Ok(plan) = study::sweep::plan(&sweep, &options) else {
        return;
    };
    let work = plan.work();
    if work.joint_steps > 2e6
        || work.record_bytes > 1e8
        || sweep.plant != study::PlantKind::Analytic
    {
        return;
    }
    let rows = study::sweep::run_plan(
        &sweep,
        &plan,
        options.threads,
        &std::sync::atomic::AtomicBool::new(false),
        &|_, _, _| {},
    );
    let csv = study::sweep::rows_csv(&sweep, &rows);
    let back = study::sweep::read_rows(&sweep, &csv)
        .unwrap_or_else(|e| panic!("the CSV the sweep wrote does not read back: {e}"));
    assert_eq!(
        study::sweep::rows_csv(&sweep, &back),
        csv,
        "the CSV reads back to itself"
    );
    if let Err(e) = study::sweep::rows_arrow(&sweep, &rows) {
        panic!("the rows do not form an Arrow table: {e}");
    }
    let _ = study::sweep::summary_json(&sweep, &rows);
    let dir = std::env::temp_dir().join(format!("smc_arm_fuzz_sweep_{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_ok() {
        if let Err(e) = study::figure::sweep_figures(&sweep, &rows, &dir) {
            panic!("the figures do not draw: {e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

fn urdf_case(text: &str) {
    let Ok(model) = dynamics::Model::from_urdf_str(text) else {
        return;
    };
    let n = model.dof();
    let mut data = dynamics::Data::new(&model);
    let states: [f64; 4] = [0.0, 0.3, -1.7, 1e3];
    for &x in &states {
        let q: Vec<f64> = (0..n).map(|i| x * (1.0 + 0.1 * i as f64)).collect();
        let dq: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
        let tau = vec![1.0; n];
        let finite = |what: &str, v: &[f64]| {
            assert!(
                v.iter().all(|x| x.is_finite()),
                "{what} is not finite at q = {q:?}: {v:?}"
            );
        };
        let kinematics = model.forward_kinematics(&mut data, &q);
        assert!(
            kinematics.is_ok(),
            "forward kinematics refused a q of n entries: {kinematics:?}"
        );
        if let Ok(h) = model.crba(&mut data, &q) {
            finite("H", h.as_slice());
        }
        if let Ok(t) = model.rnea(&mut data, &q, &dq, &tau) {
            finite("RNEA", t);
        }
        if let Ok(ddq) = model.forward_dynamics(&mut data, &q, &dq, &tau) {
            finite("forward dynamics", ddq);
        }
        if let Ok(c) = model.coriolis_matrix(&mut data, &q, &dq) {
            finite("C", c.as_slice());
        }
        if let Ok(g) = model.gravity(&mut data, &q) {
            finite("g", g);
        }
        if let (Ok(k), Ok(v)) = (
            model.kinetic_energy(&mut data, &q, &dq),
            model.potential_energy(&mut data, &q),
        ) {
            finite("energy", &[k, v]);
        }
    }
    let search = dynamics::BoundsSearch {
        grid: 3,
        samples: 64,
        refine_starts: 1,
        refine_sweeps: 2,
        refine_states: 64,
    };
    if let Ok(Some(b)) = model.bounds(&search, &std::sync::atomic::AtomicBool::new(false)) {
        finite_all("bounds", &[b.lambda_h, b.lambda_big_h, b.k_g, b.k_c]);
    }
    let first = &model.joints()[0].name;
    let _ = model.locked(&[(first.as_str(), 0.1)]);
    if let Ok(mut plant) = plant::RapierPlant::new(&model, 1e-4) {
        use control::Plant;
        let _ = plant.step(&vec![0.1; n], &vec![0.0; n], 1e-3);
    }
}

fn finite_all(what: &str, v: &[f64]) {
    assert!(v.iter().all(|x| x.is_finite()), "{what} not finite: {v:?}");
}

fn controllers_case(draws: &str) {
    let draws: Vec<u64> = draws.split(' ').filter_map(|d| d.parse().ok()).collect();
    let mut k = 0;
    let mut draw = || {
        k += 1;
        draws.get(k - 1).copied().unwrap_or(0)
    };
    let Ok(model) = dynamics::sample::crs_a465() else {
        return;
    };
    let names = control::Registry::builtin().names();
    let name = names[draw() as usize % names.len()];
    let Some(spec) = control::LawSpec::default_for(name) else {
        return;
    };
    let Ok(config) = spec.check(3) else {
        return;
    };
    let Ok(mut controller) = config.build(&model) else {
        return;
    };
    let mut value = |d: u64| -> f64 {
        match d % 4 {
            0 => NUMBERS[(d / 4) as usize % NUMBERS.len()]
                .parse()
                .unwrap_or(0.0),
            _ => {
                let mut r = Rng(d);
                (r.unit() - 0.5) * 10f64.powi((d % 7) as i32 - 2)
            }
        }
    };
    let vector = |d: u64, values: &mut dyn FnMut(u64) -> f64| -> Vec<f64> {
        // Mostly 3 entries; sometimes 0, 2 or 4 (every length is checked).
        let len = [3, 3, 3, 3, 3, 0, 2, 4][(d % 8) as usize];
        (0..len)
            .map(|i| values(d.rotate_left(i as u32 * 7 + 3)))
            .collect()
    };
    for step in 0..8 {
        let q = vector(draw(), &mut value);
        let dq = vector(draw(), &mut value);
        let reference = control::Reference {
            q: vector(draw(), &mut value),
            dq: vector(draw(), &mut value),
            ddq: vector(draw(), &mut value),
        };
        let mut tau = vec![0.0; [3, 3, 3, 2][(draw() % 4) as usize]];
        let t = step as f64 * 1e-3;
        if controller.compute(t, &q, &dq, &reference, &mut tau).is_ok() {
            assert!(
                tau.iter().all(|x| x.is_finite()),
                "{name} returned Ok with a non-finite torque {tau:?} (q = {q:?}, dq = {dq:?})"
            );
        }
    }
}
