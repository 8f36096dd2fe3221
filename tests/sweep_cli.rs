//! The `sweep` command as separate processes: shards run apart and merged give the unsharded
//! file row for row, and a run interrupted with Ctrl-C (SIGINT) then resumed gives the same
//! file as an uninterrupted one. Rows are compared without their wall-clock column.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SWEEP: &str = env!("CARGO_BIN_EXE_sweep");
const SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/paper.toml");

fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc_arm_sweep_cli_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file of `cases` short cases in `dir`.
fn sweep_file(dir: &Path, cases: usize, duration: f64) -> PathBuf {
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "cli"
scenario = "{SCENARIO}"
seed = 5
samples = {cases}
[[grid]]
key = "simulation.duration"
values = [{duration}]
[[random]]
key = "initial_state.q_offset_deg"
uniform = [-8.0, 8.0]
[[random]]
key = "payload.mass"
uniform = [0.0, 2.0]
"#
        ),
    )
    .unwrap();
    path
}

fn run(args: &[&str]) -> Output {
    let out = Command::new(SWEEP).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "sweep {args:?}: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The CSV without its last (wall-clock) column.
fn rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
        .collect()
}

#[test]
fn shards_run_apart_and_merged_equal_the_unsharded_run() {
    let dir = folder("shards");
    let file = sweep_file(&dir, 7, 0.2);
    let f = file.to_str().unwrap();
    let whole = dir.join("whole");
    run(&[f, "--out", whole.to_str().unwrap(), "--threads", "2"]);
    let expected = rows(&whole.join("results.csv"));
    assert_eq!(
        expected.len(),
        1 + 7 * 2,
        "header + 7 cases x 2 controllers"
    );
    for shards in [2usize, 3] {
        let out = dir.join(format!("sharded{shards}"));
        let mut parts = Vec::new();
        for k in 1..=shards {
            run(&[
                f,
                "--out",
                out.to_str().unwrap(),
                "--shard",
                &format!("{k}/{shards}"),
                "--threads",
                "1",
            ]);
            let part = out.join(format!("results-{k}-of-{shards}.csv"));
            assert!(part.with_extension("arrow").exists());
            parts.push(part.to_str().unwrap().to_string());
        }
        let merged = dir.join(format!("merged{shards}"));
        let mut args = vec![f, "--merge"];
        args.extend(parts.iter().map(String::as_str));
        args.extend(["--out", merged.to_str().unwrap()]);
        run(&args);
        assert_eq!(
            rows(&merged.join("results.csv")),
            expected,
            "{shards} shards"
        );
        assert!(merged.join("summary.json").exists());
        assert!(merged.join("results.arrow").exists());
    }
}

#[test]
fn a_run_interrupted_by_ctrl_c_and_resumed_equals_an_uninterrupted_one() {
    let dir = folder("resume");
    // Enough runs on one thread (300, about 2 s here) that a SIGINT after half a second finds
    // the sweep under way; a machine that finishes first is the second branch below.
    let file = sweep_file(&dir, 150, 0.5);
    let f = file.to_str().unwrap();
    let whole = dir.join("whole");
    run(&[f, "--out", whole.to_str().unwrap(), "--threads", "2"]);
    let expected = rows(&whole.join("results.csv"));
    let out = dir.join("interrupted");
    let child = Command::new(SWEEP)
        .args([f, "--out", out.to_str().unwrap(), "--threads", "1"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let first = child.wait_with_output().unwrap();
    let partial = out.join("results.csv");
    let stderr = String::from_utf8_lossy(&first.stderr);
    if first.status.code() == Some(130) {
        // Cut short: every completed row kept, in a file that reads as a sweep file, and no
        // summary of a partial run.
        let kept = rows(&partial);
        assert!(kept.len() < expected.len(), "{stderr}");
        assert!(expected.starts_with(&kept[..1]), "same header");
        assert!(
            !out.join("summary.json").exists(),
            "no summary of a partial run"
        );
    } else {
        // Every run was in before the SIGINT (or before it was handled): a whole file, its
        // summary and success; the resume below is then a no-op, still checked.
        assert!(first.status.success(), "{stderr}");
        assert_eq!(rows(&partial), expected, "{stderr}");
        assert!(out.join("summary.json").exists(), "{stderr}");
        eprintln!("note: the sweep finished before the SIGINT cut it short");
    }
    run(&[f, "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(rows(&partial), expected);
    assert!(out.join("summary.json").exists());
    // Without --resume an existing file is not replaced.
    let again = Command::new(SWEEP)
        .args([f, "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
}

/// Runs `sweep` and returns its output, whatever its status.
fn attempt(args: &[&str]) -> Output {
    Command::new(SWEEP).args(args).output().unwrap()
}

#[test]
fn a_run_killed_outright_loses_only_the_runs_under_way_and_a_second_run_is_refused() {
    let dir = folder("kill");
    let file = sweep_file(&dir, 150, 0.5);
    let f = file.to_str().unwrap();
    let whole = dir.join("whole");
    run(&[f, "--out", whole.to_str().unwrap(), "--threads", "2"]);
    let expected = rows(&whole.join("results.csv"));
    let out = dir.join("killed");
    let o = out.to_str().unwrap();
    let mut child = Command::new(SWEEP)
        .args([f, "--out", o, "--threads", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(600));
    // A second sweep into the same folder while the first holds it: refused at once, naming
    // the first's process.
    let second = attempt(&[f, "--out", o, "--resume", "--threads", "1"]);
    let journal = out.join("results.journal.csv");
    let killed_midway = child.try_wait().unwrap().is_none();
    if killed_midway {
        let stderr = String::from_utf8_lossy(&second.stderr);
        assert!(!second.status.success(), "{stderr}");
        assert!(
            stderr.contains(&format!("PID {}", child.id())),
            "the refusal names the running sweep: {stderr}"
        );
        child.kill().unwrap();
        child.wait().unwrap();
        // SIGKILL: no handler ran, yet the journal holds every run that ended.
        let kept = std::fs::read_to_string(&journal).unwrap();
        assert!(
            kept.lines().count() > 1,
            "rows were journaled as they ended"
        );
        assert!(
            !out.join("results.csv").exists(),
            "nothing was written at the end"
        );
        // A line cut by the kill (simulated: half a row appended) is dropped on resume.
        let mut cut = kept.clone();
        cut.push_str(&kept.lines().nth(1).unwrap()[..20]);
        std::fs::write(&journal, cut).unwrap();
    } else {
        child.wait().unwrap();
        eprintln!("note: the sweep finished before the kill");
    }
    run(&[f, "--out", o, "--resume"]);
    assert_eq!(rows(&out.join("results.csv")), expected);
    assert!(
        !journal.exists(),
        "the journal is gone once the file holds its rows"
    );
    assert!(out.join("summary.json").exists());
}

#[test]
fn resume_and_merge_refuse_rows_of_another_sweep_cut_files_and_duplicates() {
    let dir = folder("refuse");
    let file = sweep_file(&dir, 3, 0.1);
    let f = file.to_str().unwrap();
    let first = dir.join("first");
    run(&[f, "--out", first.to_str().unwrap()]);
    let results = first.join("results.csv");
    let text = std::fs::read_to_string(&results).unwrap();
    let refused = |args: &[&str], says: &str| {
        let o = attempt(args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} was accepted");
        assert!(
            stderr.contains(says),
            "{args:?}: expected `{says}` in: {stderr}"
        );
    };
    let part = |tag: &str, body: &str| {
        let p = dir.join(format!("{tag}.csv"));
        std::fs::write(&p, body).unwrap();
        p.to_str().unwrap().to_string()
    };
    let merged = dir.join("merged");
    let m = merged.to_str().unwrap();
    let cut = part("cut", &text[..text.len() - 10]);
    refused(&[f, "--merge", &cut, "--out", m], "cut");
    let twice = part(
        "twice",
        &format!("{text}{}\n", text.lines().nth(2).unwrap()),
    );
    refused(&[f, "--merge", &twice, "--out", m], "twice");
    let banana = part("banana", &text.replacen(",complete,", ",banana,", 1));
    refused(&[f, "--merge", &banana, "--out", m], "banana");
    let r = results.to_str().unwrap();
    refused(&[f, "--merge", r, "--shard", "1/2", "--out", m], "--shard");
    refused(&[f, "--merge", r, "--resume", "--out", m], "--resume");
    refused(
        &[f, "--shard", "1/2", "--figures", m, "--out", m],
        "--figures",
    );
    // Another sweep: the same file with one axis's range changed. Its rows, resumed or merged,
    // are refused by their fingerprint before anything runs.
    let other = dir.join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("[0.0, 2.0]", "[0.0, 3.0]"),
    )
    .unwrap();
    let g = other.to_str().unwrap();
    refused(&[g, "--merge", r, "--out", m], "another sweep");
    refused(
        &[g, "--out", first.to_str().unwrap(), "--resume"],
        "another sweep",
    );
    // A row of a case the sweep does not have.
    let fingerprint = text.lines().nth(1).unwrap().split(',').nth(2).unwrap();
    let beyond = part(
        "beyond",
        &text.replacen(
            &format!("\n0,proposed,{fingerprint}"),
            &format!("\n99,proposed,{fingerprint}"),
            1,
        ),
    );
    refused(
        &[f, "--merge", &beyond, "--out", m],
        "case 99, but this sweep has 3 cases",
    );
    // The merge never replaces a results file that is not one of its parts.
    let copy = part("copy", &text);
    refused(
        &[f, "--merge", &copy, "--out", first.to_str().unwrap()],
        "is not one of the parts",
    );
    run(&[f, "--merge", r, "--out", first.to_str().unwrap()]);
    assert!(!merged.join("results.csv").exists());
    // A sweep refused by its work estimate leaves nothing that the next run must --resume.
    let long = dir.join("long.toml");
    std::fs::write(
        &long,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("values = [0.1]", "values = [100000.0]"),
    )
    .unwrap();
    let refused_out = dir.join("long_out");
    refused(
        &[
            long.to_str().unwrap(),
            "--out",
            refused_out.to_str().unwrap(),
        ],
        "--allow-long",
    );
    assert!(!refused_out.join("results.journal.csv").exists());
    assert!(!refused_out.join("results.csv").exists());
}

const CLUSTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/cluster");

/// The cluster scripts as Slurm and Kubernetes call them (the index in the environment):
/// shards from Slurm's 1-based array index and from Kubernetes' 0-based completion index,
/// merged by merge.sh, equal the unsharded run; merge.sh refuses while a shard is missing.
#[test]
fn the_cluster_scripts_shard_and_merge_like_the_unsharded_run() {
    let dir = folder("cluster");
    let file = sweep_file(&dir, 5, 0.2);
    let whole = dir.join("whole");
    run(&[file.to_str().unwrap(), "--out", whole.to_str().unwrap()]);
    let expected = rows(&whole.join("results.csv"));
    let out = dir.join("cluster");
    let script = |name: &str, index: Option<(&str, &str)>| {
        let mut c = Command::new("sh");
        c.arg(Path::new(CLUSTER).join(name))
            .env("SWEEP_FILE", &file)
            .env("SHARDS", "3")
            .env("OUT", &out)
            .env("SWEEP_BIN", SWEEP)
            .env("THREADS", "1")
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX");
        if let Some((key, value)) = index {
            c.env(key, value);
        }
        c.output().unwrap()
    };
    // Shard 1 from Slurm, shard 2 from Kubernetes (index 1), then a merge that must refuse.
    assert!(
        script("shard.sh", Some(("SLURM_ARRAY_TASK_ID", "1")))
            .status
            .success()
    );
    assert!(
        script("shard.sh", Some(("JOB_COMPLETION_INDEX", "1")))
            .status
            .success()
    );
    let early = script("merge.sh", None);
    assert!(!early.status.success());
    assert!(String::from_utf8_lossy(&early.stderr).contains("results-3-of-3.csv is missing"));
    assert!(
        script("shard.sh", Some(("SLURM_ARRAY_TASK_ID", "3")))
            .status
            .success()
    );
    // Run again (a requeued task): resumes, nothing changes.
    assert!(
        script("shard.sh", Some(("SLURM_ARRAY_TASK_ID", "3")))
            .status
            .success()
    );
    let none = script("shard.sh", None);
    assert_eq!(none.status.code(), Some(2));
    let merged = script("merge.sh", None);
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(rows(&out.join("results.csv")), expected);
    assert!(out.join("results.arrow").exists() && out.join("summary.json").exists());
}

/// The Kubernetes manifests run as many pods as they declare shards, on a sweep file the image
/// holds; the Dockerfile ships the scripts they call.
#[test]
fn the_kubernetes_manifests_agree_with_their_shards() {
    let read = |name: &str| std::fs::read_to_string(Path::new(CLUSTER).join(name)).unwrap();
    let value_after = |text: &str, key: &str| -> String {
        let lines: Vec<&str> = text.lines().collect();
        let k = lines
            .iter()
            .position(|l| l.trim() == format!("- name: {key}"))
            .unwrap_or_else(|| panic!("no env {key}"));
        lines[k + 1]
            .trim()
            .trim_start_matches("value:")
            .trim()
            .trim_matches('"')
            .to_string()
    };
    let job = read("k8s-sweep.yaml");
    let merge = read("k8s-merge.yaml");
    let completions: String = job
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions:"))
        .unwrap()
        .trim()
        .to_string();
    assert!(job.contains("completionMode: Indexed"));
    assert_eq!(value_after(&job, "SHARDS"), completions);
    assert_eq!(value_after(&merge, "SHARDS"), completions);
    for text in [&job, &merge] {
        let sweep = value_after(text, "SWEEP_FILE");
        let bundled = sweep.strip_prefix("/opt/smc-arm/").unwrap();
        assert!(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(bundled).exists(),
            "{sweep}"
        );
        assert_eq!(value_after(text, "OUT"), value_after(&job, "OUT"));
    }
    let docker = read("Dockerfile");
    assert!(docker.contains("examples/cluster/shard.sh") && docker.contains("merge.sh"));
    assert!(docker.contains("COPY --from=build /src/assets /opt/smc-arm/assets"));
}

/// A stdout that cannot take the notices (`sweep ... > /dev/full`, or `| head -1`) loses only
/// the notices: the sweep exits 0 and writes every file, without a panic.
#[test]
fn a_full_stdout_loses_only_the_notices() {
    let dir = folder("full_stdout");
    let sweep = sweep_file(&dir, 2, 0.1);
    let out_dir = dir.join("out");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(SWEEP)
        .args([sweep.to_str().unwrap(), "--out", out_dir.to_str().unwrap()])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for file in ["results.csv", "results.arrow", "summary.json"] {
        assert!(out_dir.join(file).is_file(), "{file}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--threads` is range-checked before any work: 0 and u64::MAX are errors naming the range.
#[test]
fn threads_out_of_range_are_refused_at_parse() {
    let dir = folder("threads");
    let sweep = sweep_file(&dir, 2, 0.1);
    for bad in ["0", "18446744073709551615", "many"] {
        let out = Command::new(SWEEP)
            .args([sweep.to_str().unwrap(), "--threads", bad])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{bad}");
        assert!(stderr.contains("from 1 to 1024"), "{bad}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
