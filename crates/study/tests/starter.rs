//! The starter scenario of any URDF: on the bundled arm, a 7-joint arm and a branching tree
//! (written by the tests), every registered controller runs the default duration at the default
//! control rate without diverging, inside the joint ranges and ratings.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

#[path = "../../../tests/support/robots.rs"]
mod robots;

use std::path::PathBuf;

use study::{PlantKind, StarterOptions, starter_scenario};

/// The test robots' URDFs, written to a folder of the test's own (`tag`): tests run in
/// parallel.
fn test_urdfs(tag: &str) -> Vec<(&'static str, PathBuf)> {
    let dir = std::env::temp_dir().join(format!("smc_arm_starter_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut out = vec![(
        "crs_a465",
        PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/crs_a465/crs_a465.urdf"
        )),
    )];
    for (name, text) in [
        ("seven_joint_arm", robots::seven_joint_arm()),
        ("branching_tree", robots::branching_tree()),
    ] {
        let path = dir.join(format!("{name}.urdf"));
        std::fs::write(&path, text).unwrap();
        out.push((name, path));
    }
    out
}

#[test]
fn starter_scenarios_run_every_controller_without_divergence() {
    for (name, urdf) in test_urdfs("run") {
        let (scenario, text) = starter_scenario(&urdf, &[], &StarterOptions::default()).unwrap();
        assert!(
            scenario.warnings.is_empty(),
            "{name}: the starter leaves the ratings: {:?}",
            scenario.warnings
        );
        assert_eq!(
            scenario.controllers.len(),
            control::LAW_NAMES.len(),
            "{text}"
        );
        let runs = study::run_controllers(
            &scenario,
            &scenario.controllers,
            PlantKind::Analytic,
            &scenario.config,
        )
        .unwrap();
        for run in &runs {
            eprintln!(
                "{name} {}: RMSE {:?} deg, max |e| after transient {:?}, stop {:?}",
                run.controller, run.metrics.rmse_deg, run.metrics.max_abs_e_after_deg, run.stop
            );
        }
        for run in runs {
            assert!(
                run.is_complete(),
                "{name} {}: {:?}\n{text}",
                run.controller,
                run.stop
            );
        }
    }
}

#[test]
fn starter_scenario_is_written_whole_loads_and_is_never_overwritten() {
    let (_, urdf) = test_urdfs("write").into_iter().nth(1).unwrap();
    let out = urdf.with_file_name("written_starter.toml");
    let _ = std::fs::remove_file(&out);
    let lock = vec![("j4".to_string(), 0.1)];
    let text =
        study::write_starter_scenario(&urdf, &lock, &StarterOptions::default(), &out).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // Loads from its own folder, with the joint locked.
    let scenario = study::Scenario::load(&out).unwrap();
    assert_eq!(scenario.model.dof(), 6);
    assert!(scenario.model.joints().iter().all(|j| j.name != "j4"));
    // A second write is refused, and the file is untouched.
    let e = study::write_starter_scenario(&urdf, &[], &StarterOptions::default(), &out)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("written_starter.toml") && e.contains("exists"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // No temporary file is left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty());
}
