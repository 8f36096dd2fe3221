//! The starter scenario of any URDF: on the bundled arm, a 7-joint arm and a branching tree
//! (written by the tests), every registered controller runs the default duration at the default
//! control rate without diverging, inside the joint ranges and ratings.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

#[path = "../../../tests/support/robots.rs"]
mod robots;

use std::path::PathBuf;

use study::{PlantKind, StarterOptions, starter_scenario};

/// A folder of the test's own (`tag`): tests run in parallel.
fn test_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc_arm_starter_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The test robots' URDFs, written to a folder of the test's own (`tag`).
fn test_urdfs(tag: &str) -> Vec<(&'static str, PathBuf)> {
    let dir = test_dir(tag);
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
        ("mimic_gripper", robots::mimic_gripper()),
    ] {
        let path = dir.join(format!("{name}.urdf"));
        std::fs::write(&path, text).unwrap();
        out.push((name, path));
    }
    out
}

/// `laws` of `scenario` run on the analytic plant.
fn run_on_analytic(scenario: &study::Scenario, laws: &[control::LawConfig]) -> Vec<control::Run> {
    study::run_controllers(
        scenario,
        laws,
        PlantKind::Analytic,
        &scenario.config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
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
            control::Registry::builtin().names().len(),
            "{text}"
        );
        if name == "mimic_gripper" {
            // Coordinates only, the followers named with what they follow.
            assert_eq!(scenario.model.dof(), 4);
            assert!(
                text.contains("# finger_right = -1.0 finger_left + 0.04")
                    && text.contains("# tip_joint = -5.0 finger_left + 0.0"),
                "{text}"
            );
        }
        let runs = run_on_analytic(&scenario, &scenario.controllers);
        for run in &runs {
            eprintln!(
                "{name} {}: RMSE {:?} (rad or m), max |e| after transient {:?}, stop {:?}",
                run.controller, run.metrics.rmse, run.metrics.max_abs_e_after, run.stop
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

/// Baseline gains for a scenario that does not configure the law (the viewer's
/// `--controller computed_torque` on the paper scenario): computed torque at the stated
/// bandwidth w on an exact model, without perturbation, starting 10 deg behind at the
/// reference's velocity, is the critically damped e(t) = e(0) (1 + w t) e^(-w t) on every joint.
#[test]
fn baseline_computed_torque_is_critically_damped_at_the_stated_bandwidth() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/paper.toml"
    );
    let mut scenario = study::Scenario::load(path).unwrap();
    scenario.task.perturbation = control::Perturbation::default();
    scenario.set_duration(0.3).unwrap();
    scenario.set_record_rate(1000.0).unwrap();
    let registry = control::Registry::builtin();
    let (spec, _) = study::model_gains(&scenario, registry, "computed_torque")
        .unwrap()
        .unwrap();
    // The bandwidth the gains state: Lambda = w, Kp = w^2, Kd = 2 w.
    let pd = spec
        .get::<control::laws::computed_torque::ComputedTorque>()
        .unwrap();
    let control::Gain::Scalar(w) = pd.lambda else {
        panic!("{pd:?}")
    };
    assert_eq!(
        (pd.kp.clone(), pd.kd.clone()),
        (control::Gain::Scalar(w * w), control::Gain::Scalar(2.0 * w))
    );
    assert_eq!(
        w,
        study::BASELINE_BANDWIDTH,
        "20 kHz allows the full bandwidth"
    );
    let law = spec.check(3).unwrap();
    let runs = run_on_analytic(&scenario, &[law]);
    let r = &runs[0].recording;
    let e0 = -10f64.to_radians();
    let mut worst: f64 = 0.0;
    for (k, &t) in r.t.iter().enumerate() {
        let expected = e0 * (1.0 + w * t) * (-w * t).exp();
        for i in 0..3 {
            worst = worst.max((r.e[3 * k + i] - expected).abs());
        }
    }
    // The torque is held over 50 us periods: a deviation of order w T = 0.25 % of e(0).
    assert!(worst < 0.01 * e0.abs(), "worst deviation {worst:e} rad");
    // Every law that chooses gains from the model gets gains that pass its own checks.
    for law in registry.names() {
        if let Some((spec, note)) = study::model_gains(&scenario, registry, law).unwrap() {
            assert!(spec.check(3).is_ok(), "{law}");
            assert!(!note.is_empty(), "{law}");
        }
    }
}

/// A URDF with a moving link whose inertia no rigid body has is refused, naming the link and
/// the remedy; the starter with `balance_inertia` writes the key into the scenario, which then
/// loads from its file with the same balanced model and the warning.
#[test]
fn a_starter_with_balanced_inertia_writes_the_key_and_reloads_the_same_model() {
    let dir = test_dir("balance");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ))
    .unwrap();
    // The forearm's moments (0.001, 0.001, 0.01): 0.001 + 0.001 < 0.01.
    let original =
        r#"<inertia ixx="0.0011491" ixy="0" ixz="0" iyy="0.0013629" iyz="0" izz="0.0011924"/>"#;
    assert!(text.contains(original));
    let bad = text.replace(
        original,
        r#"<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.01"/>"#,
    );
    let urdf = dir.join("unphysical_forearm.urdf");
    std::fs::write(&urdf, bad).unwrap();

    let e = starter_scenario(&urdf, &[], &StarterOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`forearm`") && e.contains("balance_inertia"),
        "{e}"
    );

    let options = StarterOptions {
        balance_inertia: true,
        ..StarterOptions::default()
    };
    let (scenario, text) = starter_scenario(&urdf, &[], &options).unwrap();
    assert!(text.contains("\nbalance_inertia = true\n"), "{text}");
    let [warning] = scenario.model.warnings() else {
        panic!("{:?}", scenario.model.warnings());
    };
    assert!(warning.to_string().contains("`forearm`"), "{warning}");
    let out = dir.join("balanced_starter.toml");
    let _ = std::fs::remove_file(&out);
    study::write_starter_scenario(&urdf, &[], &options, &out).unwrap();
    let reloaded = study::Scenario::load(&out).unwrap();
    assert_eq!(reloaded.model.warnings(), scenario.model.warnings());
    let (mut a, mut b) = (
        dynamics::Data::new(&scenario.model),
        dynamics::Data::new(&reloaded.model),
    );
    let q = [0.3, -0.4, 0.9];
    assert_eq!(
        scenario.model.crba(&mut a, &q).unwrap(),
        reloaded.model.crba(&mut b, &q).unwrap()
    );
}

/// A light link under heavy joint damping is a stiff system: D / H = 2.5e5 1/s here, so that
/// RK4 at a quarter of the control period (h lambda >= 3 at 20 kHz, 31 at 2 kHz) diverges. The starter integrates
/// it with h lambda_max(H^-1 D) <= 2, inside RK4's stability interval (2.79 on the negative
/// real axis), and every controller completes; the A465 keeps a quarter of the period.
#[test]
fn the_starter_integrates_stiff_joint_damping_stably() {
    let dir = test_dir("stiff");
    let urdf = dir.join("stiff_pendulum.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="stiff_pendulum"><link name="base"/>
  <link name="rod"><inertial><origin xyz="0.1 0 0"/><mass value="0.1"/>
    <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="swing" type="revolute"><parent link="base"/><child link="rod"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" velocity="3" effort="500"/>
    <dynamics damping="250"/></joint></robot>"#,
    )
    .unwrap();
    // H = I_yy + m 0.1^2 = 1.001e-3 kg m^2, D = 250 N m s/rad: lambda = 2.4975e5 1/s.
    let lambda = 250.0 / (1e-6 + 0.1 * 0.01);
    let options = StarterOptions {
        duration: 3.0,
        ..StarterOptions::default()
    };
    let (scenario, text) = starter_scenario(&urdf, &[], &options).unwrap();
    let step = scenario.plants.analytic.step;
    let period = scenario.config.control_period;
    assert!(step * lambda <= 2.0 + 1e-9, "{step} {lambda}\n{text}");
    assert!(step < period / 4.0, "{step} {period}");
    assert!(text.contains("lambda_max(H^-1 D)"), "{text}");
    // The file names the joints of the stiff motion (the one joint here).
    assert!(text.contains("the motion\n# swing "), "{text}");
    assert!(!text.contains("locking these joints"), "{text}");
    // At 1e5 N m s/rad, 2 500 steps a period: the file says how to run faster.
    let stiffer = dir.join("stiffer_pendulum.urdf");
    std::fs::write(
        &stiffer,
        std::fs::read_to_string(&urdf)
            .unwrap()
            .replace(r#"damping="250""#, r#"damping="1e5""#),
    )
    .unwrap();
    let (_, text) = starter_scenario(&stiffer, &[], &options).unwrap();
    assert!(text.contains("locking these joints (--lock)"), "{text}");
    for run in &run_on_analytic(&scenario, &scenario.controllers) {
        assert!(run.is_complete(), "{}: {:?}", run.controller, run.stop);
    }
    // The same scenario at a quarter of the period diverges: the finer step is needed.
    let mut coarse = scenario.clone();
    coarse.plants.analytic.step = period / 4.0;
    let diverged = run_on_analytic(&coarse, &coarse.controllers[..1]);
    assert!(!diverged[0].is_complete());

    let a465 = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ));
    let (scenario, _) = starter_scenario(&a465, &[], &StarterOptions::default()).unwrap();
    assert_eq!(
        scenario.plants.analytic.step,
        scenario.config.control_period / 4.0
    );
}

/// A point mass turned by three concurrent revolute joints (the full iCub's head on its neck)
/// has a motion that moves no inertia: the rotation about the line through the joints'
/// common point and the mass, whatever q. The starter refuses such a model with an error that
/// names the joints of that motion and the remedy; with one of them locked, or with a head of
/// real inertia, it builds the scenario.
#[test]
fn a_singular_mass_matrix_is_refused_with_the_joints_to_lock() {
    let dir = test_dir("singular");
    let urdf = |head_moment: &str| {
        format!(
            r#"<robot name="neck"><link name="base"/>
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="5"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.02"/></inertial></link>
  <link name="neck_1"/><link name="neck_2"/>
  <link name="head"><inertial><origin xyz="0.03 0.02 0.1"/><mass value="1.3"/>
    <inertia ixx="{head_moment}" ixy="0" ixz="0" iyy="{head_moment}" iyz="0" izz="{head_moment}"/></inertial></link>
  <joint name="waist" type="revolute"><parent link="base"/><child link="torso"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="2" effort="200"/></joint>
  <joint name="neck_pitch" type="revolute"><parent link="torso"/><child link="neck_1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-0.7" upper="0.5" velocity="2" effort="20"/></joint>
  <joint name="neck_roll" type="revolute"><parent link="neck_1"/><child link="neck_2"/>
    <axis xyz="1 0 0"/><limit lower="-0.7" upper="0.7" velocity="2" effort="20"/></joint>
  <joint name="neck_yaw" type="revolute"><parent link="neck_2"/><child link="head"/>
    <axis xyz="0 0 1"/><limit lower="-0.9" upper="0.9" velocity="2" effort="20"/></joint>
</robot>"#
        )
    };
    let point_head = dir.join("point_head.urdf");
    std::fs::write(&point_head, urdf("0")).unwrap();
    let e = starter_scenario(&point_head, &[], &StarterOptions::default()).unwrap_err();
    let study::StudyError::SingularInertia { mode, .. } = &e else {
        panic!("{e}");
    };
    let joints: Vec<&str> = mode.iter().map(|(j, _)| j.as_str()).collect();
    assert!(
        joints.len() >= 2 && joints.iter().all(|j| j.starts_with("neck_")),
        "{e}"
    );
    assert!(e.to_string().contains("--lock"), "{e}");

    let locked = starter_scenario(
        &point_head,
        &[("neck_roll".to_string(), 0.0)],
        &StarterOptions::default(),
    );
    assert!(locked.is_ok(), "{:?}", locked.err());
    let real_head = dir.join("real_head.urdf");
    std::fs::write(&real_head, urdf("0.004")).unwrap();
    assert!(starter_scenario(&real_head, &[], &StarterOptions::default()).is_ok());
}

/// A light link on a heavy one needs a faster loop than the starter's fastest rate: the
/// scenario then carries a warning with the velocity change per period (which the scenario's
/// own comment gives too) and the remedies; the A465's starter has none.
#[test]
fn a_rate_that_cannot_tame_the_switching_terms_is_a_warning() {
    let dir = test_dir("switch");
    let urdf = dir.join("light_wrist.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="light_wrist"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="20"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="1.5"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0.01 0 0"/><mass value="0.01"/>
    <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" velocity="2" effort="500"/></joint>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" velocity="2" effort="5"/></joint>
</robot>"#,
    )
    .unwrap();
    let (scenario, text) = starter_scenario(&urdf, &[], &StarterOptions::default()).unwrap();
    let warning = scenario
        .warnings
        .iter()
        .find(|w| w.contains("in one control period"))
        .unwrap_or_else(|| panic!("{:?}\n{text}", scenario.warnings));
    assert!(
        warning.contains("20 kHz") && warning.contains("control_rate"),
        "{warning}"
    );
    assert!(text.starts_with("# Warning: "), "{text}");
    // The text of the model alone carries the same header.
    let model = dynamics::Model::from_urdf_file(&urdf).unwrap();
    let toml = study::starter_toml(&model, &urdf, &StarterOptions::default()).unwrap();
    assert!(toml.starts_with("# Warning: "), "{toml}");
    let a465 = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ));
    let (scenario, _) = starter_scenario(&a465, &[], &StarterOptions::default()).unwrap();
    assert!(scenario.warnings.is_empty(), "{:?}", scenario.warnings);
}

/// A kinematic URDF (the CRS A465 with every `<inertial>` removed, so that its links keep only
/// their shapes) is refused by the starter with the remedy named; with an inertia from
/// geometry the starter writes the key, and the scenario reloads the same model from its file.
/// A `[model] inertia_from_geometry` with both or neither of density and mass is an error.
#[test]
fn a_starter_with_inertia_from_geometry_writes_the_key_and_reloads_the_same_model() {
    let dir = test_dir("from_geometry");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ))
    .unwrap();
    let mut kinematic = String::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find("<inertial>") {
        kinematic.push_str(&rest[..start]);
        let end = rest[start..].find("</inertial>").unwrap() + start + "</inertial>".len();
        rest = &rest[end..];
    }
    kinematic.push_str(rest);
    let urdf = dir.join("kinematic.urdf");
    std::fs::write(&urdf, kinematic).unwrap();
    let e = starter_scenario(&urdf, &[], &StarterOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--inertia-from-geometry"), "{e}");

    let options = StarterOptions {
        inertia_from_geometry: Some(dynamics::InertiaFromGeometry::Density(2700.0)),
        ..StarterOptions::default()
    };
    let (scenario, text) = starter_scenario(&urdf, &[], &options).unwrap();
    assert!(
        text.contains("\ninertia_from_geometry = { density = 2700.0 }\n"),
        "{text}"
    );
    assert!(!scenario.model.warnings().is_empty());
    let out = dir.join("from_geometry.toml");
    let _ = std::fs::remove_file(&out);
    study::write_starter_scenario(&urdf, &[], &options, &out).unwrap();
    let reloaded = study::Scenario::load(&out).unwrap();
    assert_eq!(reloaded.model.warnings(), scenario.model.warnings());
    for (a, b) in scenario.model.joints().iter().zip(reloaded.model.joints()) {
        assert_eq!(a.inertia, b.inertia);
    }
    let written = std::fs::read_to_string(&out).unwrap();
    for (bad, what) in [
        ("{ density = 2700.0, mass = 3.0 }", "exactly one"),
        ("{ }", "exactly one"),
        ("{ density = -1.0 }", "density"),
    ] {
        let path = dir.join("bad_geometry.toml");
        std::fs::write(&path, written.replace("{ density = 2700.0 }", bad)).unwrap();
        let e = study::Scenario::load(&path).unwrap_err().to_string();
        assert!(
            e.contains("model.inertia_from_geometry") && e.contains(what),
            "{bad}: {e}"
        );
    }
}

/// Names and numbers from a stranger's URDF or the command line reach the starter's TOML
/// escaped: a robot named `arm "v2"`, a joint name with a quote and one with a line break, a
/// lock of the quoted joint and a velocity rating of 1e19 (a `max_speed` that `{}` would print
/// as an integer literal beyond TOML's) give a file that loads, with the names intact; one
/// joint locked twice is an error that names it.
#[test]
fn the_starter_escapes_what_it_takes_from_the_urdf_and_the_command_line() {
    let dir = test_dir("escape");
    let urdf = dir.join("odd.urdf");
    let text = robots::seven_joint_arm()
        .replace(
            "<robot name=\"seven_joint_arm\">",
            "<robot name=\"arm &quot;v2&quot;\">",
        )
        .replace("name=\"j2\"", "name=\"j&quot;2\"")
        .replace("name=\"j5\"", "name=\"j&#10;5\"")
        .replacen("velocity=\"2\"", "velocity=\"1e19\"", 1);
    assert!(
        text.contains("j&#10;5") && text.contains("1e19"),
        "the edits took"
    );
    std::fs::write(&urdf, text).unwrap();
    let lock = vec![("j\"2".to_string(), 0.25)];
    let (scenario, toml) = starter_scenario(&urdf, &lock, &StarterOptions::default()).unwrap();
    assert_eq!(scenario.name, "arm \"v2\"_starter");
    let names: Vec<&str> = scenario
        .model
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert!(names.contains(&"j\n5"), "{names:?}");
    assert!(!names.contains(&"j\"2"), "locked: {names:?}");
    let max_speed: f64 = toml
        .lines()
        .find_map(|l| l.strip_prefix("max_speed = "))
        .and_then(|v| v.split('#').next())
        .map(|v| v.trim().parse().unwrap())
        .unwrap();
    assert_eq!(
        max_speed, 1e20,
        "ten times the 1e19 rating, written as a float"
    );
    // Every comment stays one line: no line of the file is a bare fragment of a name.
    assert!(toml.lines().all(|l| !l.starts_with('5')), "{toml}");
    let twice = vec![("j1".to_string(), 0.0), ("j1".to_string(), 0.5)];
    let e = starter_scenario(&urdf, &twice, &StarterOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`j1`") && e.contains("locked twice") && e.contains("0.5"),
        "{e}"
    );
    let every: Vec<(String, f64)> = ["j1", "j\"2", "j3", "j4", "j\n5", "j6", "j7"]
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let e = starter_scenario(&urdf, &every, &StarterOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("7 locks leave no moving joint"), "{e}");
}
