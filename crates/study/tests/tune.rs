//! The tuner: the same file and seed give the same evaluations bit for bit whatever the
//! threads and lanes; the best gains rerun alone give the metrics the tune reported; on
//! computed torque with the exact model and no perturbation, where a faster loop always tracks
//! better, the tune drives the stiffness to the top of its box; bad tune files name the key.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use study::sweep::SweepOptions;
use study::tune::{
    Evaluation, Tune, evaluations_arrow, evaluations_csv, read_evaluations, run_tune,
};

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("smc_arm_tune_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/scenarios/paper.toml"
);

/// A tune file of computed torque over `kp` (log, [10, 2500]) and `kd` (log, [1, 200]) on
/// 0.5 s of the paper scenario without its perturbation, at 2 kHz.
fn computed_torque_tune(tag: &str, evaluations: usize, extra: &str) -> PathBuf {
    let d = dir(tag);
    let path = d.join("tune.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "ct"
scenario = "{PAPER}"
law = "computed_torque"
evaluations = {evaluations}
seed = 3
{extra}
[[gain]]
key = "kp"
low = 10.0
high = 2500.0
log = true

[[gain]]
key = "kd"
low = 1.0
high = 200.0
log = true

[objective]
rmse = 1.0

[[case]]
"simulation.duration" = 0.5
"simulation.control_rate" = 2000
"perturbation.scale" = 0.0
"#
        ),
    )
    .unwrap();
    path
}

fn options(threads: usize, lanes: usize) -> SweepOptions {
    SweepOptions {
        threads,
        lanes,
        ..SweepOptions::default()
    }
}

#[test]
fn the_same_seed_gives_the_same_tune_on_any_threads_and_lanes() {
    let tune = Tune::load(computed_torque_tune("same", 24, "")).unwrap();
    let stop = AtomicBool::new(false);
    let run = |threads, lanes| {
        run_tune(&tune, &options(threads, lanes), &[], &stop, &|_, _, _| {})
            .unwrap()
            .evaluations
            .iter()
            .map(|e| {
                (
                    e.objective.to_bits(),
                    e.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                )
            })
            .collect::<Vec<_>>()
    };
    let one = run(1, 1);
    assert_eq!(one.len(), 24);
    assert_eq!(one, run(2, 8));
}

#[test]
fn a_faster_loop_wins_and_the_best_reruns_to_the_reported_metrics() {
    let tune = Tune::load(computed_torque_tune("best", 120, "")).unwrap();
    let stop = AtomicBool::new(false);
    let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    let best = &result.evaluations[result.best.unwrap()];
    assert!(best.feasible);
    // Exact model, no perturbation: the error obeys dde + kd de + kp e = 0, whose RMSE falls
    // as kp grows (with kd near critical), so the best kp is at the box's top.
    let kp = best.values[0];
    assert!(kp > 0.9 * 2500.0, "best kp {kp}, kd {}", best.values[1]);
    // The best gains run alone, as paper_table would, give the reported metrics exactly.
    let mut scenario = tune.scenario.clone();
    scenario.config.duration = 0.5;
    scenario.config.control_period = 1.0 / 2000.0;
    scenario.task.perturbation = scenario.task.perturbation.scaled(0.0);
    let runs = study::run_controllers(
        &scenario,
        std::slice::from_ref(best.config.as_ref().unwrap()),
        study::PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let rmse: Vec<f64> = runs[0]
        .metrics
        .rmse
        .iter()
        .map(|r| r.to_degrees())
        .collect();
    assert_eq!(rmse, best.rows[0].rmse);
}

#[test]
fn random_search_spends_the_same_budget() {
    let tune = Tune::load(computed_torque_tune("random", 20, "optimiser = \"random\"")).unwrap();
    let stop = AtomicBool::new(false);
    let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    assert_eq!(result.evaluations.len(), 20);
    assert!(result.evaluations.iter().all(|e| e.values.len() == 2));
}

#[test]
fn bad_tune_files_name_the_key() {
    let good = std::fs::read_to_string(computed_torque_tune("bad", 10, "")).unwrap();
    let d = dir("bad_cases");
    for (from, to, words) in [
        (
            "key = \"kp\"",
            "key = \"kq\"",
            &["gain[0].key", "kq", "kp"][..],
        ),
        ("low = 10.0", "low = -1.0", &["gain[0]", "low > 0"][..]),
        (
            "law = \"computed_torque\"",
            "law = \"nope\"",
            &["law", "nope", "pid"][..],
        ),
        ("evaluations = 10", "evaluations = 0", &["evaluations"][..]),
        ("rmse = 1.0", "rmse = 0.0", &["objective"][..]),
        (
            "\"perturbation.scale\" = 0.0",
            "\"perturbation.scale\" = 0.0\n\"controllers.computed_torque.kp\" = 3.0",
            &["case[0]", "not a gain"][..],
        ),
        ("seed = 3", "seed = 3\nspeed = 2", &["speed"][..]),
    ] {
        assert!(good.contains(from), "fixture: {from}");
        let path = d.join("t.toml");
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let e = Tune::load(&path).unwrap_err().to_string();
        for w in words {
            assert!(e.contains(w), "{to}: `{w}` not in: {e}");
        }
    }
}

/// best.toml is a `[[controllers]]` table that loads back to the same gains, and a folder
/// without one is an error that names the file.
#[test]
fn the_best_table_loads_back_to_the_same_gains() {
    let tune = Tune::load(computed_torque_tune("load", 10, "")).unwrap();
    let stop = AtomicBool::new(false);
    let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    let best = &result.evaluations[result.best.unwrap()];
    let d = dir("load_best");
    std::fs::write(
        d.join("best.toml"),
        study::tune::controllers_table(best.config.as_ref().unwrap()).unwrap(),
    )
    .unwrap();
    assert_eq!(
        study::tune::load_best(&d, 3).unwrap(),
        *best.config.as_ref().unwrap()
    );
    let e = study::tune::load_best(&d.join("none"), 3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("best.toml"), "{e}");
}

/// An evaluation bit for bit apart from wall times: index, generation, objective, feasible,
/// coordinates, and per case the RMSE, peak and total-variation torques.
type Bits = (usize, usize, u64, bool, Vec<u64>, Vec<Vec<u64>>);

fn bits(evaluations: &[Evaluation]) -> Vec<Bits> {
    evaluations
        .iter()
        .map(|e| {
            (
                e.index,
                e.generation,
                e.objective.to_bits(),
                e.feasible,
                e.values.iter().map(|v| v.to_bits()).collect(),
                e.rows
                    .iter()
                    .map(|r| {
                        r.rmse
                            .iter()
                            .chain(&r.max_tau)
                            .chain(&r.tv_tau)
                            .map(|v| v.to_bits())
                            .collect()
                    })
                    .collect(),
            )
        })
        .collect()
}

/// A tune cut short (here by a smaller budget, which also cuts a CMA-ES generation in part),
/// written to CSV, read back and resumed with the full budget ends with exactly the
/// evaluations of the uninterrupted tune; a record that is not what this tune draws is refused.
#[test]
fn a_resumed_tune_ends_where_an_uninterrupted_one_does() {
    let stop = AtomicBool::new(false);
    let whole = Tune::load(computed_torque_tune("resume_whole", 36, "")).unwrap();
    let straight = run_tune(&whole, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    let cut = Tune::load(computed_torque_tune("resume_cut", 15, "")).unwrap();
    let first = run_tune(&cut, &options(1, 4), &[], &stop, &|_, _, _| {}).unwrap();
    assert_eq!(first.evaluations.len(), 15);
    let text = evaluations_csv(&cut, &first.evaluations);
    let recorded = read_evaluations(&whole, &text).unwrap();
    assert_eq!(bits(&recorded), bits(&first.evaluations));
    let resumed = run_tune(&whole, &options(2, 8), &recorded, &stop, &|_, _, _| {}).unwrap();
    assert_eq!(bits(&resumed.evaluations), bits(&straight.evaluations));
    assert_eq!(resumed.best, straight.best);
    assert!(resumed.evaluations.iter().all(|e| e.config.is_some()));
    // Another tune's record: one objective changed in its last digit.
    let mut forged = recorded.clone();
    forged[3].objective = f64::from_bits(forged[3].objective.to_bits() + 1);
    let e = run_tune(&whole, &options(2, 8), &forged, &stop, &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("evaluation 3") && e.contains("another tune"),
        "{e}"
    );
    // A header of other gains is refused by name.
    let other = text.replacen("kp,kd", "kp,kq", 1);
    let e = read_evaluations(&whole, &other).unwrap_err();
    assert!(e.contains("header"), "{e}");
}

/// The Arrow table has the CSV's columns and one row per candidate and case.
#[test]
fn the_arrow_table_holds_the_csv_columns() {
    use arrow_array::Array;
    let tune = Tune::load(computed_torque_tune("arrow", 8, "")).unwrap();
    let stop = AtomicBool::new(false);
    let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    let bytes = evaluations_arrow(&tune, &result.evaluations).unwrap();
    let csv = evaluations_csv(&tune, &result.evaluations);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let reader = arrow_ipc::reader::FileReader::try_new(std::io::Cursor::new(bytes), None).unwrap();
    let schema = reader.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, header);
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, csv.lines().count() - 1);
    let objective = batches[0]
        .column(3)
        .as_any()
        .downcast_ref::<arrow_array::Float64Array>()
        .unwrap();
    assert_eq!(objective.value(0), result.evaluations[0].objective);
    assert_eq!(objective.null_count(), 0);
}

/// `gains = "every"` tunes any registered law with no per-law table: each per-joint gain one
/// factor on its start, the law's constants left alone; a short tune of every law runs.
#[test]
fn every_law_tunes_with_gains_every() {
    let d = dir("every");
    let path = d.join("every.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "every"
scenario = "{PAPER}"
law = "pid"
optimiser = "random"
evaluations = 2
gains = "every"
spread = 4.0

[objective]
rmse = 1.0

[[case]]
"simulation.duration" = 0.05
"#
        ),
    )
    .unwrap();
    let stop = AtomicBool::new(false);
    for law in control::Registry::builtin().names() {
        let tune = Tune::load_for(&path, Some(law)).unwrap();
        assert_eq!(tune.start.name(), law);
        assert!(!tune.gains.is_empty(), "{law}");
        for g in &tune.gains {
            assert!(g.relative && g.log && !g.per_joint, "{law}: {g:?}");
            assert_eq!((g.low, g.high), (0.25, 4.0));
        }
        let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
        assert_eq!(result.evaluations.len(), 2, "{law}");
        // The start is run as it is, outside the budget, at factor 1 on every gain.
        assert_eq!(result.start.config.as_ref(), Some(&tune.start), "{law}");
        assert!(result.start.values.iter().all(|f| (f - 1.0).abs() < 1e-12));
        // A factor scales the start's every joint: the shape across the joints is kept.
        let start = serde_json::to_value(&tune.start).unwrap();
        for e in &result.evaluations {
            let Some(config) = &e.config else { continue };
            let tuned = serde_json::to_value(config).unwrap();
            for (g, factor) in tune.gains.iter().zip(&e.values) {
                let a = start[&g.key].as_array().unwrap();
                let b = tuned[&g.key].as_array().unwrap();
                for (x, y) in a.iter().zip(b) {
                    let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                    assert!((y - x * factor).abs() <= 1e-12 * y.abs(), "{law} {}", g.key);
                }
            }
        }
    }
    // The PID's three gains are per joint; SFSSMC's exponents are constants, not tuned.
    let pid = Tune::load_for(&path, Some("pid")).unwrap();
    let keys: Vec<&str> = pid.gains.iter().map(|g| g.key.as_str()).collect();
    assert_eq!(keys, ["kd", "ki", "kp"]);
    let sfssmc = Tune::load_for(&path, Some("sfssmc")).unwrap();
    assert!(sfssmc.gains.iter().all(|g| g.key != "gamma1"));
}

/// Gains that break the law's own conditions make the candidate invalid, not the tune: the
/// paper's law needs lambda_s / (1 + mu_s) > 1 (its condition (8)), which factors below
/// 0.55 on lambda_s = 2 break.
#[test]
fn gains_the_law_refuses_are_invalid_candidates() {
    let d = dir("refused");
    let path = d.join("refused.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "refused"
scenario = "{PAPER}"
law = "proposed"
evaluations = 6
optimiser = "random"

[[gain]]
key = "lambda_s"
low = 0.1
high = 0.5
relative = true

[objective]
rmse = 1.0

[[case]]
"simulation.duration" = 0.05
"#
        ),
    )
    .unwrap();
    let tune = Tune::load(&path).unwrap();
    let stop = AtomicBool::new(false);
    let result = run_tune(&tune, &options(2, 8), &[], &stop, &|_, _, _| {}).unwrap();
    assert_eq!(result.evaluations.len(), 6);
    for e in &result.evaluations {
        assert!(e.config.is_none() && !e.feasible);
        assert_eq!(e.rows[0].status, "invalid");
        assert!(
            e.rows[0].reason.contains("lambda_s"),
            "{}",
            e.rows[0].reason
        );
        assert_eq!(e.objective, 2e6);
    }
}
