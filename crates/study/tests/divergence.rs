//! A study in which a controller diverges still reports the others, and says when, which joint
//! and why for the one that diverged.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use study::{PlantKind, RunReport, RunStatus, Scenario};

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/scenarios/paper.toml"
);

fn paper() -> Scenario {
    Scenario::load(PAPER).unwrap()
}

#[test]
fn a_diverging_controller_is_reported_and_the_others_still_run() {
    let mut scenario = paper();
    // The paper's gains make the sampled loop of the proposed law unstable at 1 kHz.
    scenario.set_duration(1.0).unwrap();
    scenario.set_control_rate(1000.0).unwrap();
    scenario.set_record_rate(1000.0).unwrap();
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let reports: Vec<RunReport> = runs
        .iter()
        .map(|r| RunReport::of(r, &scenario.model))
        .collect();
    for r in &reports {
        eprintln!("{}", r.summary());
    }
    let proposed = reports.iter().find(|r| r.controller == "proposed").unwrap();
    match &proposed.status {
        RunStatus::Diverged { t, joint, reason } => {
            let t = t.expect("a divergence has a time");
            assert!(t > 0.0 && t < 1.0, "{t}");
            let joint = joint.as_deref().expect("a divergence names a joint");
            assert!(["waist", "shoulder", "elbow"].contains(&joint), "{joint}");
            assert!(!reason.is_empty());
            // What it recorded up to the stop is kept, and the metrics cover those samples.
            let run = runs.iter().find(|r| r.controller == "proposed").unwrap();
            assert!(!run.recording.is_empty());
            assert!(proposed.metrics.samples > 0 && proposed.metrics.samples < 1000);
        }
        other => panic!("expected the proposed law to diverge at 1 kHz, got {other:?}"),
    }
    let sfssmc = reports.iter().find(|r| r.controller == "sfssmc").unwrap();
    assert!(sfssmc.is_complete(), "{}", sfssmc.summary());
    // The JSON form carries the status and the reason.
    let json = serde_json::to_value(proposed).unwrap();
    assert_eq!(json["status"], "diverged");
    assert!(json["joint"].is_string() && json["t"].is_number());
}

/// A run that stops between two recorded samples still shows how it ended: the control samples
/// after the last recorded one, one per period, and the state it stopped in, at the stop time.
#[test]
fn a_stopped_run_records_its_last_control_samples_and_the_stop_state() {
    let mut scenario = paper();
    scenario.set_duration(1.0).unwrap();
    // At 10 kHz the paper's proposed law stops after two control periods; with one recorded
    // sample in 500, only the tail shows them.
    scenario.set_control_rate(10_000.0).unwrap();
    scenario.set_record_rate(20.0).unwrap();
    let proposed = scenario.controller("proposed").unwrap().clone();
    let run = study::run_controllers(
        &scenario,
        std::slice::from_ref(&proposed),
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .remove(0);
    let stop = run
        .stop
        .as_ref()
        .expect("the proposed law diverges at 1 kHz");
    let t_stop = stop.diverged_at().unwrap();
    let t = &run.recording.t;
    assert!(t.len() >= 3, "the tail was not recorded: {t:?}");
    assert!(
        (t.last().unwrap() - t_stop).abs() < 1e-12,
        "{t:?} vs {t_stop}"
    );
    // Every control sample from the first on, one period apart, then the stop (which may fall
    // inside a period, where the plant failed).
    let gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let (last, periods) = gaps.split_last().unwrap();
    for g in periods {
        assert!((g - 1e-4).abs() < 1e-9, "{t:?}");
    }
    assert!(*last > 0.0 && *last <= 1e-4 + 1e-12, "{t:?}");
    let n = run.recording.n;
    assert_eq!(run.recording.q.len(), t.len() * n);
    assert_eq!(run.recording.tau.len(), t.len() * n);
    // The stop names the joint that went first.
    assert!(stop.joint().is_some_and(|j| j < n), "{stop}");
}

/// Reports carry the gains each controller ran with, in JSON and on one line of text.
#[test]
fn reports_say_which_gains_ran() {
    let scenario = paper();
    let law = scenario.controller("proposed").unwrap();
    let text = study::gains_text(law);
    assert!(text.contains("kv = [700.0, 200.0, 200.0]"), "{text}");
    assert!(!text.contains("law ="), "{text}");
    let mut short = scenario.clone();
    short.set_duration(0.01).unwrap();
    let run = study::run_controllers(
        &short,
        std::slice::from_ref(law),
        PlantKind::Analytic,
        &short.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .remove(0);
    let json = serde_json::to_value(RunReport::of(&run, &short.model).with_gains(law)).unwrap();
    assert_eq!(json["gains"]["law"], "proposed");
    assert_eq!(json["gains"]["kv"][0], 700.0);
}

/// Two controllers of one law (two gain sets) keep distinct names in runs, reports and files.
#[test]
fn two_gain_sets_of_one_law_get_distinct_labels() {
    let path = std::path::Path::new(PAPER);
    let text = std::fs::read_to_string(path).unwrap()
        + "\n[[controllers]]\nlaw = \"proposed\"\nlambda = 10.0\nkv = 900.0\nkp = 1.0\nlambda_s = 2.0\nmu_s = 0.1\n";
    let mut scenario = Scenario::from_toml(&text, path).unwrap();
    scenario.set_duration(0.01).unwrap();
    assert_eq!(
        study::controller_labels(&scenario.controllers),
        ["proposed", "sfssmc", "proposed_2"]
    );
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let names: Vec<&str> = runs.iter().map(|r| r.controller.as_str()).collect();
    assert_eq!(names, ["proposed", "sfssmc", "proposed_2"]);
    // And they really ran different gains.
    assert_ne!(runs[0].recording.tau, runs[2].recording.tau);
}
