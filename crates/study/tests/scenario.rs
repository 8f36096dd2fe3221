//! Scenario files: the bundled paper scenario is the spec's; every error case names its key.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use control::{Law, Reference};
use study::{Scenario, ScenarioError};

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/scenarios/paper.toml"
);

#[test]
fn paper_scenario_is_the_spec() {
    let s = Scenario::load(PAPER).unwrap();
    assert_eq!(s.name, "paper");
    assert_eq!(s.config.duration, 10.0);
    assert!((s.config.control_period - 50e-6).abs() < 1e-18);
    assert_eq!(s.plants.analytic.step, 25e-6);
    assert_eq!(s.plants.rapier.step, 50e-6);
    assert!(s.config.saturation.is_none());
    assert_eq!(s.controllers.len(), 2);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // q(0) = q_d(0) - 10 deg, dq(0) = dq_d(0).
    let mut r = Reference::zeros(3);
    s.task.trajectory.sample(0.0, &mut r);
    for i in 0..3 {
        assert!((s.task.q0[i] - (r.q[i] - 10f64.to_radians())).abs() < 1e-15);
        assert_eq!(s.task.dq0[i], r.dq[i]);
    }
    // The perturbation of the spec, zero before 2 s.
    let mut p = [0.0; 3];
    s.task.perturbation.sample(3.0, &mut p);
    assert!((p[2] - 1.0 * (4.0f64 * 3.0 + 2.0).sin()).abs() < 1e-15);
    s.task.perturbation.sample(1.0, &mut p);
    assert_eq!(p, [0.0; 3]);
}

fn with(replace: &str, by: &str) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(PAPER).unwrap();
    assert!(text.contains(replace), "fixture: {replace}");
    Scenario::from_toml(&text.replacen(replace, by, 1), Path::new(PAPER))
}

fn message(r: Result<Scenario, ScenarioError>, case: &str) -> String {
    match r {
        Ok(_) => panic!("expected an error for {case}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn scenario_errors_name_file_key_and_value() {
    let cases: [(&str, &str, &[&str]); 18] = [
        (
            "kv = [700.0, 200.0, 200.0]",
            "kv = \"abc\"",
            &["kv", "string \"abc\"", "a number, or an array of numbers"],
        ),
        (
            "q_offset_deg = -10.0",
            "q_offset_deg = [1.0, \"x\", 2.0]",
            &["q_offset_deg", "string \"x\"", "expected f64"],
        ),
        (
            "duration = 10.0",
            "duration = 10.0\nspeed = 3",
            &["unknown field", "speed"],
        ),
        (
            "control_rate = 20000.0",
            "control_rate = -5.0",
            &["simulation.control_rate", "-5"],
        ),
        (
            "control_rate = 20000.0",
            "control_rate = \"fast\"",
            &["control_rate"],
        ),
        (
            "step = 25e-6",
            "step = 1e-3",
            &["plant.analytic.step", "control period"],
        ),
        (
            "step = 50e-6",
            "step = 50e-6\nsubsteps = 2",
            &["unknown field", "substeps"],
        ),
        (
            "record_rate = 1000.0",
            "record_rate = 50000.0",
            &["simulation.record_rate"],
        ),
        (
            "kv = [700.0, 200.0, 200.0]",
            "kv = [700.0, -200.0, 200.0]",
            &["controllers[0].kv", "-200"],
        ),
        (
            "kv = [700.0, 200.0, 200.0]",
            "kv = [700.0, 200.0]",
            &["controllers[0].kv"],
        ),
        ("\nmu_s = 0.1", "\nmu_s = 1.5", &["condition (8)"]),
        ("law = \"sfssmc\"", "law = \"magic\"", &["magic"]),
        ("kind = \"sum_of_sines\"", "kind = \"spline\"", &["spline"]),
        (
            "urdf = \"../crs_a465/crs_a465.urdf\"",
            "urdf = \"missing.urdf\"",
            &["missing.urdf"],
        ),
        (
            "amplitude = [2.0, 1.5, 1.0]",
            "amplitude = [2.0, 1.5]",
            &["perturbation[0]", "3"],
        ),
        // A steady-state window after the end of the run would report max |e| = 0.
        (
            "transient_end = 8.0",
            "transient_end = 12.0",
            &[
                "simulation.transient_end",
                "12",
                "before the end of the run",
            ],
        ),
        // A package folder that does not exist.
        (
            "urdf = \"../crs_a465/crs_a465.urdf\"",
            "urdf = \"../crs_a465/crs_a465.urdf\"\npackage_paths = { arm = \"no/such/dir\" }",
            &["model.package_paths.arm", "no/such/dir", "existing folder"],
        ),
        // A lock of a joint the model does not have names it and the joints there are.
        (
            "urdf = \"../crs_a465/crs_a465.urdf\"",
            "urdf = \"../crs_a465/crs_a465.urdf\"\nlock = { wrist = 0.0 }",
            &["`wrist`", "waist", "shoulder", "elbow"],
        ),
    ];
    for (from, to, needles) in cases {
        let m = message(with(from, to), to);
        assert!(m.contains("paper.toml"), "no file named: {m}");
        for needle in needles {
            assert!(
                m.contains(needle),
                "`{from}` -> `{to}`: `{m}` lacks `{needle}`"
            );
        }
    }
    let e = Scenario::load("/nonexistent/scenario.toml").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/scenario.toml"));
}

/// The keys of earlier versions, `simulation.plant_step` and `simulation.rapier_step`, still
/// set the plants' steps, with a warning that names the new table.
#[test]
fn deprecated_step_keys_still_work_with_a_warning() {
    let text = std::fs::read_to_string(PAPER).unwrap();
    let start = text.find("[plant.analytic]").unwrap();
    let end = text.find("# The proposed law").unwrap();
    let old = format!("{}{}", &text[..start], &text[end..]).replacen(
        "record_rate = 1000.0",
        "record_rate = 1000.0\nplant_step = 20e-6\nrapier_step = 40e-6",
        1,
    );
    // Beside the table that replaced it, a deprecated key is an error naming both.
    let both = text.replacen(
        "record_rate = 1000.0",
        "record_rate = 1000.0\nplant_step = 20e-6",
        1,
    );
    let e = Scenario::from_toml(&both, Path::new(PAPER))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("simulation.plant_step") && e.contains("[plant.analytic]"),
        "{e}"
    );
    let s = Scenario::from_toml(&old, Path::new(PAPER)).unwrap();
    assert_eq!(s.plants.analytic.step, 20e-6);
    assert_eq!(s.plants.rapier.step, 40e-6);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("simulation.plant_step") && w.contains("[plant.analytic]")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn out_of_rating_trajectory_warns_or_fails_when_strict() {
    let s = with("offset = [0.0, 0.3, 0.6]", "offset = [0.0, 1.5, 0.6]").unwrap();
    // The trajectory leaves the shoulder's range, and so does its start (10 deg off it).
    assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
    assert!(
        s.warnings.iter().any(|w| w.contains("initial_state")
            && w.contains("joint `shoulder` starts at")
            && w.contains("outside its range")),
        "{:?}",
        s.warnings
    );
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("shoulder") && w.contains("position")),
        "{:?}",
        s.warnings
    );
    let text = std::fs::read_to_string(PAPER)
        .unwrap()
        .replacen("offset = [0.0, 0.3, 0.6]", "offset = [0.0, 1.5, 0.6]", 1)
        .replacen(
            "saturation = false",
            "saturation = false\nstrict_limits = true",
            1,
        );
    let e = Scenario::from_toml(&text, Path::new(PAPER)).unwrap_err();
    assert!(e.to_string().contains("shoulder"), "{e}");
    // A trajectory inside the ranges but a start outside: the start is the error.
    let text = std::fs::read_to_string(PAPER)
        .unwrap()
        .replacen("q_offset_deg = -10.0", "q_offset_deg = -1000.0", 1)
        .replacen(
            "saturation = false",
            "saturation = false\nstrict_limits = true",
            1,
        );
    let e = Scenario::from_toml(&text, Path::new(PAPER))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("initial_state") && e.contains("inside the joint's range"),
        "{e}"
    );
}

#[test]
fn huge_runs_load_at_once_and_are_refused_before_they_run() {
    use study::{PlantKind, WorkEstimate};
    // duration = 1e9 s: the trajectory check spreads its 10^6 samples out instead of taking
    // 10^12, and the work estimate refuses the run with its figures.
    let s = with("duration = 10.0", "duration = 1e9").unwrap();
    let work = WorkEstimate::new(&s.config, PlantKind::Analytic, &s.plants, 3, 2);
    let e = work.check(true).unwrap_err().to_string();
    assert!(e.contains("2.000e13 control samples"), "{e}");
    // A tiny RK4 step: refused with the substep count, whatever the confirmation.
    let s = with("step = 25e-6", "step = 1e-300").unwrap();
    let work = WorkEstimate::new(&s.config, PlantKind::Analytic, &s.plants, 3, 2);
    assert!(
        work.check(true)
            .unwrap_err()
            .to_string()
            .contains("5.000e295 plant substeps")
    );
    // Long but possible: refused unless confirmed.
    let s = with("duration = 10.0", "duration = 1e5").unwrap();
    let work = WorkEstimate::new(&s.config, PlantKind::Analytic, &s.plants, 3, 2);
    assert!(work.check(false).is_err());
    assert!(work.check(true).is_ok());
}

#[test]
fn range_errors_name_the_line_of_the_key() {
    let text = std::fs::read_to_string(PAPER).unwrap();
    let line_of = |needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    for (from, to, key) in [
        (
            "max_speed = 50.0",
            "max_speed = -5.0",
            "simulation.max_speed",
        ),
        ("step = 25e-6", "step = -1.0", "plant.analytic.step"),
        (
            "kv = [700.0, 200.0, 200.0]",
            "kv = [700.0, -200.0, 200.0]",
            "controllers[0].kv[1]",
        ),
    ] {
        let e = message(with(from, to), from);
        let line = line_of(from.split(" =").next().unwrap());
        assert!(e.contains(&format!("paper.toml:{line}: `{key}`")), "{e}");
    }
}

/// `law = "NAME"` alone is the law with its documented default gains, for every registered
/// law; a gain given beside it replaces only that gain.
#[test]
fn a_law_named_alone_takes_its_default_gains() {
    let text = std::fs::read_to_string(PAPER).unwrap();
    let head = &text[..text.find("[[controllers]]").unwrap()];
    let registry = control::Registry::builtin();
    for name in registry.names() {
        let s = Scenario::from_toml(
            &format!("{head}[[controllers]]\nlaw = \"{name}\"\n"),
            Path::new(PAPER),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let default = registry.default_spec(name).unwrap().check(3).unwrap();
        assert_eq!(s.controllers, [default], "{name}");
    }
    let s = Scenario::from_toml(
        &format!("{head}[[controllers]]\nlaw = \"pid\"\nki = 7.0\n"),
        Path::new(PAPER),
    )
    .unwrap();
    let gains = s.controllers[0].gains::<control::laws::pid::Pid>().unwrap();
    let default =
        control::laws::pid::Pid::parse(&control::laws::pid::Pid::default_spec(), 3).unwrap();
    let written = toml::Value::try_from(gains).unwrap();
    let expected = toml::Value::try_from(&default).unwrap();
    assert_eq!(written["ki"], toml::Value::try_from(vec![7.0; 3]).unwrap());
    assert_eq!(written["kp"], expected["kp"]);
    assert_eq!(written["kd"], expected["kd"]);
}
