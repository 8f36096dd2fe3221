//! A study in which a controller diverges still reports the others, and says when, which joint
//! and why for the one that diverged.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use study::{PlantKind, RunReport, RunStatus, Scenario};

#[test]
fn a_diverging_controller_is_reported_and_the_others_still_run() {
    let mut scenario = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    ))
    .unwrap();
    // The paper's gains make the sampled loop of the proposed law unstable at 1 kHz.
    scenario.set_duration(1.0).unwrap();
    scenario.set_control_rate(1000.0).unwrap();
    scenario.set_record_rate(1000.0).unwrap();
    let runs = study::run_controllers(
        &scenario,
        &scenario.controllers,
        PlantKind::Analytic,
        &scenario.config,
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
        RunStatus::Complete => panic!("expected the proposed law to diverge at 1 kHz"),
    }
    let sfssmc = reports.iter().find(|r| r.controller == "sfssmc").unwrap();
    assert!(sfssmc.is_complete(), "{}", sfssmc.summary());
    // The JSON form carries the status and the reason.
    let json = serde_json::to_value(proposed).unwrap();
    assert_eq!(json["status"], "diverged");
    assert!(json["joint"].is_string() && json["t"].is_number());
}
