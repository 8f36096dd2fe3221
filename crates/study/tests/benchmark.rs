//! The benchmark: the same leaderboard bit for bit whatever the threads and lanes (apart from
//! wall times); laws that use no model score the same with and without a model error, and
//! model-based ones do not; the tuning protocol never overlaps the scored runs; bad files and
//! missing or altered robots are clear errors.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use study::benchmark::{
    Benchmark, BenchmarkOptions, leaderboard, leaderboard_markdown, run_benchmark,
};

const ASSETS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("smc_arm_benchmark_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small benchmark of the bundled A465: 1.5 s runs at 2 kHz, two protocols, 4 evaluations.
fn small(tag: &str, extra: &str) -> PathBuf {
    let path = dir(tag).join("benchmark.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "small"
seed = 3
control_rate = 2000.0
duration = 1.5
[score]
rmse = 1.0
max_e_after = 1.0
peak_over_effort = 0.1
[tuning]
t0 = 10.0
duration = 1.0
evaluations = 4
quick_evaluations = 2
spread = 10.0
[[robot]]
name = "crs_a465"
bundled = true
urdf = "{ASSETS}/crs_a465/crs_a465.urdf"
quick = true
[[protocol]]
name = "nominal"
quick = true
[[protocol]]
name = "inertia_plus50"
settings = {{ "model_error.inertia" = 0.5 }}
{extra}
"#
        ),
    )
    .unwrap();
    path
}

fn without_wall(mut json: serde_json::Value) -> serde_json::Value {
    json.as_object_mut().unwrap().remove("wall_s");
    json
}

#[test]
fn the_leaderboard_is_the_same_on_any_threads_and_model_free_laws_ignore_model_error() {
    let bench = Benchmark::load(small("same", ""), Path::new("/nonexistent")).unwrap();
    let laws = control::Registry::builtin().names();
    let stop = AtomicBool::new(false);
    let run = |threads: usize, lanes: usize| {
        let options = BenchmarkOptions {
            threads,
            lanes,
            allow_long: false,
        };
        let result = run_benchmark(&bench, &options, &stop, &|_, _, _| {}).unwrap();
        let board = leaderboard(&bench, &result, &laws);
        (board.to_json(&bench, &result), board, result)
    };
    let (json, board, result) = run(2, 8);
    let (json1, _, _) = run(1, 3);
    assert_eq!(without_wall(json.clone()), without_wall(json1));
    assert_eq!(result.tuned.len(), laws.len());
    assert_eq!(board.cells.len(), 2);
    assert_eq!(board.standings.len(), laws.len());
    // Places 1..=n, each law once.
    let mut places: Vec<usize> = board.standings.iter().map(|s| s.place).collect();
    places.sort();
    assert_eq!(places, (1..=laws.len()).collect::<Vec<_>>());
    // A model error reaches only the laws that are given the model: the paper's model-free law
    // and the PID score the same bits; computed torque does not.
    let score = |protocol: &str, law: &str, gains: &str| {
        board
            .cells
            .iter()
            .find(|c| c.protocol == protocol)
            .unwrap()
            .entries
            .iter()
            .find(|e| e.law == law && e.gains == gains)
            .unwrap()
            .score
    };
    for law in ["proposed", "pid", "super_twisting"] {
        for gains in ["starter", "tuned"] {
            assert_eq!(
                score("nominal", law, gains).to_bits(),
                score("inertia_plus50", law, gains).to_bits(),
                "{law} {gains}"
            );
        }
    }
    assert_ne!(
        score("nominal", "computed_torque", "starter"),
        score("inertia_plus50", "computed_torque", "starter")
    );
    // Tuned gains are never worse than the start on the tuning protocol.
    for t in &result.tuned {
        assert!(t.objective <= t.start_objective, "{}: {t:?}", t.law);
        assert!(t.evaluations == 4);
    }
    let figures = dir("figures");
    let written = study::benchmark::benchmark_figures(&bench, &board, &figures).unwrap();
    assert_eq!(written.len(), 4);
    let png = image::open(figures.join("ranks.png")).unwrap();
    // One row per law below the title: the map grows with the registry.
    assert!(png.height() as usize >= 34 * laws.len(), "{}", png.height());
    let text = leaderboard_markdown(&bench, &board, &result);
    assert!(
        text.contains("| 1 | `") && text.contains("crs_a465"),
        "{text}"
    );
}

#[test]
fn bad_benchmark_files_and_robots_are_clear_errors() {
    let robots = dir("robots");
    let good = std::fs::read_to_string(small("bad", "")).unwrap();
    let d = dir("bad_cases");
    let public = format!(
        "[[robot]]\nname = \"ur5\"\nurdf = \"ur_description/urdf/ur5_robot.urdf\"\nsha256 = \"{}\"\n",
        "0".repeat(64)
    );
    for (from, to, words) in [
        ("t0 = 10.0", "t0 = 1.0", &["tuning.t0", "must not see"][..]),
        ("spread = 10.0", "spread = 1.0", &["tuning.spread"][..]),
        (
            "evaluations = 4",
            "evaluations = 0",
            &["tuning.evaluations"][..],
        ),
        (
            "name = \"nominal\"",
            "name = \"nominal\"\nsettings = { \"controllers.pid.kp\" = 1.0 }",
            &["protocol[0].settings", "controllers"][..],
        ),
        (
            "name = \"inertia_plus50\"",
            "name = \"nominal\"",
            &["protocol[1].name", "unique"][..],
        ),
        (
            "[[protocol]]\nname = \"nominal\"",
            &format!("{public}[[protocol]]\nname = \"nominal\""),
            &["robot[1].urdf", "fetch_robots.py"][..],
        ),
        ("seed = 3", "seed = 3\nspeed = 2", &["speed"][..]),
    ] {
        assert!(good.contains(from), "fixture: {from}");
        let path = d.join("b.toml");
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let e = Benchmark::load(&path, &robots).unwrap_err().to_string();
        for w in words {
            assert!(e.contains(w), "{to}: `{w}` not in: {e}");
        }
    }
    // A public robot present but of another version: its SHA-256 names both.
    let urdf = robots.join("ur_description/urdf/ur5_robot.urdf");
    std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
    std::fs::copy(format!("{ASSETS}/crs_a465/crs_a465.urdf"), &urdf).unwrap();
    let path = d.join("b.toml");
    std::fs::write(
        &path,
        good.replacen(
            "[[protocol]]\nname = \"nominal\"",
            &format!("{public}[[protocol]]\nname = \"nominal\""),
            1,
        ),
    )
    .unwrap();
    let e = Benchmark::load(&path, &robots).unwrap_err().to_string();
    let found = study::benchmark::sha256_hex(&std::fs::read(&urdf).unwrap());
    assert!(e.contains("robot[1].sha256") && e.contains(&found), "{e}");
}

/// SHA-256 of the empty string and of "abc" (FIPS 180-2's examples).
#[test]
fn sha256_matches_the_standard_examples() {
    assert_eq!(
        study::benchmark::sha256_hex(b""),
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
    );
    assert_eq!(
        study::benchmark::sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
}

/// The bundled benchmark file loads (without the public robots: its first error is the
/// missing UR5 or SO-101, which names the fetch script).
#[test]
fn the_bundled_benchmark_file_reads() {
    let e = Benchmark::load(
        format!("{ASSETS}/benchmark/benchmark.toml"),
        Path::new("/nonexistent_robots"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("robot[1].urdf") && e.contains("fetch_robots.py"),
        "{e}"
    );
}
