//! The rapier multibody plant against the core's analytic model of the same URDF.
// Tests unwrap: a failure is the test failing.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop
)]

use control::{AnalyticPlant, Plant};
use dynamics::{Data, Model};
use plant::RapierPlant;

#[path = "support/quoted.rs"]
mod quoted;
#[path = "support/robots.rs"]
mod robots;

fn crs_a465() -> Model {
    dynamics::sample::crs_a465().unwrap()
}

use robots::test_models;

/// A state inside the joint ranges (continuous joints within a turn).
fn state_in_range(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            if j.limits.has_finite_range() {
                let (lo, hi) = (j.limits.lower, j.limits.upper);
                lo + (hi - lo) * rng.next()
            } else {
                -3.0 + 6.0 * rng.next()
            }
        })
        .collect()
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| lo + (hi - lo) * self.next()).collect()
    }
}

#[test]
fn mass_matrix_equals_crba() {
    for (name, model) in test_models() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut plant = RapierPlant::new(&model, 1e-6).unwrap();
        let mut rng = Rng(11);
        for _ in 0..20 {
            let q = state_in_range(&model, &mut rng);
            let dq = rng.vector(n, -1.0, 1.0);
            plant.set_state(0.0, &q, &dq).unwrap();
            plant.step(&vec![0.0; n], &vec![0.0; n], 1e-6).unwrap();
            let q_at = plant.q_at_last_step().to_vec();
            for i in 0..n {
                assert!(
                    (q_at[i] - q[i]).abs() < 1e-15,
                    "{name}: set_state did not take: {q_at:?} vs {q:?}"
                );
            }
            let m = plant.mass_matrix().unwrap();
            let h = model.crba(&mut data, &q).unwrap();
            let scale = h.norm();
            let err = (&m - h).norm() / scale;
            assert!(
                err < 1e-9,
                "{name}: relative error {err:e}\nrapier {m}\ncrba {h}"
            );
        }
    }
}

/// One rapier step's velocity change under torques and forces tends to the analytic forward
/// dynamics as the step shrinks: on the trees and prismatic joints too, so the force pairs of
/// the prismatic joints and the torque pairs of the tree's joints act where they should.
#[test]
fn one_step_acceleration_tends_to_forward_dynamics_on_every_test_robot() {
    for (name, model) in test_models().into_iter().skip(1) {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng(5);
        let q = state_in_range(&model, &mut rng);
        let dq = rng.vector(n, -0.8, 0.8);
        let tau = rng.vector(n, -6.0, 6.0);
        let expected = model
            .forward_dynamics(&mut data, &q, &dq, &tau)
            .unwrap()
            .to_vec();
        let norm = expected.iter().map(|a| a * a).sum::<f64>().sqrt();
        let mut errors = Vec::new();
        for dt in [1e-4, 1e-5, 1e-6] {
            let mut plant = RapierPlant::new(&model, dt).unwrap();
            plant.set_state(0.0, &q, &dq).unwrap();
            plant.step(&tau, &vec![0.0; n], dt).unwrap();
            let err = (0..n)
                .map(|i| ((plant.dq()[i] - dq[i]) / dt - expected[i]).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm;
            errors.push(err);
        }
        eprintln!("{name}: relative acceleration errors at dt = 1e-4..1e-6: {errors:?}");
        assert!(errors[2] < 1e-3, "{name}: {errors:?}");
        assert!(
            errors[2] < errors[0] * 0.1,
            "{name}: not converging: {errors:?}"
        );
    }
}

/// A free swing of the 7-joint arm and of the tree from rest: rapier (first order, 25 us)
/// against RK4 (25 us), within 1e-3 of the joints' travel over 0.5 s.
#[test]
fn free_swing_of_the_test_robots_agrees_with_rk4() {
    for (name, model) in test_models().into_iter().skip(1) {
        let n = model.dof();
        let mut rng = Rng(9);
        let q0 = state_in_range(&model, &mut rng);
        let zero = vec![0.0; n];
        let mut rapier = RapierPlant::new(&model, 25e-6).unwrap();
        let mut rk4 = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
        rapier.set_state(0.0, &q0, &zero).unwrap();
        rk4.set_state(0.0, &q0, &zero).unwrap();
        let mut worst: f64 = 0.0;
        let mut travel: f64 = 0.0;
        for _ in 0..500 {
            rapier.step(&zero, &zero, 1e-3).unwrap();
            rk4.step(&zero, &zero, 1e-3).unwrap();
            for i in 0..n {
                worst = worst.max((rapier.q()[i] - rk4.q()[i]).abs());
                travel = travel.max((rk4.q()[i] - q0[i]).abs());
            }
        }
        eprintln!("{name}: free swing 0.5 s: max |q_rapier - q_rk4| = {worst:e}, travel {travel}");
        assert!(travel > 0.3, "{name}: nothing moved ({travel})");
        assert!(
            worst < 1e-3 * travel,
            "{name}: {worst} over a travel of {travel}"
        );
    }
}

#[test]
fn one_step_acceleration_tends_to_forward_dynamics() {
    let model = crs_a465();
    let mut data = Data::new(&model);
    let q = [0.3, 0.5, -0.7];
    let dq = [0.8, -0.6, 1.1];
    let tau = [2.0, -5.0, 1.5];
    let expected = model
        .forward_dynamics(&mut data, &q, &dq, &tau)
        .unwrap()
        .to_vec();
    let mut errors = Vec::new();
    for dt in [1e-3, 1e-4, 1e-5, 1e-6] {
        let mut plant = RapierPlant::new(&model, dt).unwrap();
        plant.set_state(0.0, &q, &dq).unwrap();
        plant.step(&tau, &[0.0; 3], dt).unwrap();
        let acc: Vec<f64> = (0..3).map(|i| (plant.dq()[i] - dq[i]) / dt).collect();
        let err = (0..3)
            .map(|i| (acc[i] - expected[i]).powi(2))
            .sum::<f64>()
            .sqrt()
            / expected.iter().map(|a| a * a).sum::<f64>().sqrt();
        errors.push(err);
    }
    eprintln!("relative acceleration errors at dt = 1e-3..1e-6: {errors:?}");
    for w in errors.windows(2) {
        assert!(w[1] < w[0] * 0.5, "not converging: {errors:?}");
    }
    assert!(errors[3] < 1e-4, "{errors:?}");
}

/// Max |q_rapier - q_rk4| over a 1 s free swing from rest (tau = 0), rapier at `step`.
fn free_swing_error(model: &Model, step: f64) -> f64 {
    let q0 = [0.2, 0.6, -0.4];
    let mut rapier = RapierPlant::new(model, step).unwrap();
    let mut rk4 = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    rapier.set_state(0.0, &q0, &[0.0; 3]).unwrap();
    rk4.set_state(0.0, &q0, &[0.0; 3]).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        rapier.step(&[0.0; 3], &[0.0; 3], 1e-3).unwrap();
        rk4.step(&[0.0; 3], &[0.0; 3], 1e-3).unwrap();
        for i in 0..3 {
            worst = worst.max((rapier.q()[i] - rk4.q()[i]).abs());
        }
    }
    // The arm really swings: the shoulder falls through several radians.
    assert!((rk4.q()[1] - q0[1]).abs() > 1.0);
    worst
}

#[test]
fn free_swing_agrees_with_rk4() {
    // rapier integrates to first order: its error against RK4 (whose own error at 25 us is
    // below 1e-10 rad here) is proportional to its step. Tolerance: 2e-4 rad at 50 us, 1e-4 rad
    // at 25 us (measured 1.6e-4 and 8e-5), and halving the step must about halve the error.
    let model = crs_a465();
    let e50 = free_swing_error(&model, 50e-6);
    let e25 = free_swing_error(&model, 25e-6);
    eprintln!(
        "free swing, 1 s: max |q_rapier - q_rk4| = {e50:e} rad at 50 us, {e25:e} rad at 25 us"
    );
    assert!(e50 < 2e-4 && e25 < 1e-4, "{e50} {e25}");
    let ratio = e50 / e25;
    assert!(
        ratio > 1.7 && ratio < 2.3,
        "first-order convergence expected, ratio {ratio}"
    );
}

#[test]
fn paper_scenario_rmse_agrees_with_the_analytic_plant() {
    use study::{PlantKind, Scenario};
    let scenario = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenarios/paper.toml"
    ))
    .unwrap();
    let run = |kind: PlantKind| {
        study::run_controllers(
            &scenario,
            &scenario.controllers,
            kind,
            &scenario.config,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap()
        .into_iter()
        .map(|run| run.completed().unwrap())
        .collect::<Vec<_>>()
    };
    let analytic = run(PlantKind::Analytic);
    let rapier = run(PlantKind::Rapier);
    let mut worst: f64 = 0.0;
    for (a, r) in analytic.iter().zip(&rapier) {
        assert_eq!(a.controller, r.controller);
        for i in 0..3 {
            let rel = (r.metrics.rmse[i] - a.metrics.rmse[i]).abs() / a.metrics.rmse[i];
            eprintln!(
                "{} joint {i}: RMSE analytic {:.5} rapier {:.5} ({:.3} %)",
                a.controller,
                a.metrics.rmse[i],
                r.metrics.rmse[i],
                100.0 * rel
            );
            assert!(rel < 0.01, "{} joint {i}: {rel}", a.controller);
            worst = worst.max(rel);
        }
    }
    // docs/results.md quotes the largest difference: it is this run's, at the precision the
    // page prints it with, so that the page cannot drift from the code.
    let page =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/results.md")).unwrap();
    let row = page
        .lines()
        .find(|l| l.starts_with("| the paper study's RMSE per joint, rapier"))
        .expect("the cross-validation row of docs/results.md");
    let quoted = row
        .split("within ")
        .nth(1)
        .and_then(|rest| rest.split(" %").next())
        .expect("`within X %` in the row");
    assert_eq!(
        quoted::as_quoted(100.0 * worst, quoted),
        quoted,
        "docs/results.md says the RMSEs agree within {quoted} %; the largest difference is {:.4} %",
        100.0 * worst
    );
}

#[test]
fn bad_steps_are_clear_errors() {
    for step in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        let e = RapierPlant::new(&crs_a465(), step)
            .err()
            .expect("a step that is not finite and > 0 is refused");
        assert!(e.to_string().contains("step"), "{e}");
    }
}

/// Mesh collision shapes never stop the plant: an arm described by meshes (package://, files
/// that do not even exist) moves exactly as the same arm with primitive shapes, since every
/// collider is disabled and massless.
#[test]
fn mesh_collision_shapes_do_not_change_the_motion() {
    let primitive = robots::seven_joint_arm();
    let meshes = primitive.replace(
        r#"<collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision>"#,
        r#"<collision><geometry><mesh filename="package://nowhere/link.stl" scale="0.001 0.001 0.001"/></geometry></collision>"#,
    );
    assert_ne!(primitive, meshes);
    let a = Model::from_urdf_str(&primitive).unwrap();
    let b = Model::from_urdf_str(&meshes).unwrap();
    let n = a.dof();
    let mut pa = RapierPlant::new(&a, 50e-6).unwrap();
    let mut pb = RapierPlant::new(&b, 50e-6).unwrap();
    let q0 = vec![0.3; n];
    pa.set_state(0.0, &q0, &vec![0.0; n]).unwrap();
    pb.set_state(0.0, &q0, &vec![0.0; n]).unwrap();
    for _ in 0..100 {
        pa.step(&vec![0.5; n], &vec![0.0; n], 1e-3).unwrap();
        pb.step(&vec![0.5; n], &vec![0.0; n], 1e-3).unwrap();
    }
    assert_eq!(pa.q(), pb.q());
    assert!((pa.q()[1] - q0[1]).abs() > 1e-3, "nothing moved");
}

/// A chain with rotated joint frames (rpy), general axes and off-diagonal inertias: rapier and
/// the core model are independent implementations of the URDF's kinematics, so their agreement
/// checks the rpy convention, the general-axis rotation and the inertia transforms.
fn skewed_chain() -> Model {
    let link = |name: &str, com: &str, rpy: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{com}" rpy="{rpy}"/><mass value="1.3"/>
               <inertia ixx="0.02" ixy="0.003" ixz="-0.002" iyy="0.03" iyz="0.004" izz="0.025"/></inertial></link>"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str, xyz: &str, rpy: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>
               <limit lower="-3" upper="3" velocity="5" effort="50"/><dynamics damping="0.2"/></joint>"#
        )
    };
    let text = format!(
        r#"<robot name="skewed"><link name="base"/>{}{}{}{}{}{}</robot>"#,
        link("a", "0.05 0.02 0.1", "0.1 0.2 0.3"),
        link("b", "0.0 0.1 0.15", "-0.4 0.0 0.7"),
        link("c", "0.03 -0.02 0.2", "0.0 0.5 0.0"),
        joint("ja", "base", "a", "0 0 0.2", "0.3 -0.5 1.0", "0 0 1"),
        joint("jb", "a", "b", "0.1 0 0.3", "1.2 0.1 -0.4", "0.6 0.8 0"),
        joint(
            "jc",
            "b",
            "c",
            "0 0.05 0.25",
            "-0.2 0.9 0.3",
            "0.267 -0.534 0.802"
        ),
    );
    Model::from_urdf_str(&text).unwrap()
}

#[test]
fn rotated_frames_and_general_axes_agree_with_rapier() {
    let model = skewed_chain();
    let mut data = Data::new(&model);
    let mut plant = RapierPlant::new(&model, 1e-6).unwrap();
    let mut rng = Rng(5);
    for _ in 0..10 {
        let q = rng.vector(3, -2.0, 2.0);
        plant.set_state(0.0, &q, &[0.0; 3]).unwrap();
        plant.step(&[0.0; 3], &[0.0; 3], 1e-6).unwrap();
        let m = plant.mass_matrix().unwrap();
        let h = model.crba(&mut data, &q).unwrap();
        let err = (&m - h).norm() / h.norm();
        assert!(err < 1e-9, "relative error {err:e}\nrapier {m}\ncrba {h}");
        // Link poses: rapier's bodies against the model's forward kinematics.
        model.forward_kinematics(&mut data, plant.q()).unwrap();
        for (a, b) in plant
            .world_from_links()
            .iter()
            .zip(model.world_from_links(&data).unwrap())
        {
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
        }
    }
    // Gravity and damping too: a short free swing.
    let mut rapier = RapierPlant::new(&model, 10e-6).unwrap();
    let mut rk4 = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    let q0 = [0.4, -0.3, 0.8];
    rapier.set_state(0.0, &q0, &[0.0; 3]).unwrap();
    rk4.set_state(0.0, &q0, &[0.0; 3]).unwrap();
    for _ in 0..200 {
        rapier.step(&[0.0; 3], &[0.0; 3], 1e-3).unwrap();
        rk4.step(&[0.0; 3], &[0.0; 3], 1e-3).unwrap();
    }
    for i in 0..3 {
        assert!(
            (rapier.q()[i] - rk4.q()[i]).abs() < 1e-4,
            "{:?} vs {:?}",
            rapier.q(),
            rk4.q()
        );
    }
    assert!(
        (rk4.q()[0] - q0[0]).abs() + (rk4.q()[1] - q0[1]).abs() > 0.05,
        "the chain moved"
    );
}

#[test]
fn a_model_with_mimic_joints_is_refused_naming_the_joint() {
    let model = Model::from_urdf_str(&robots::mimic_gripper()).unwrap();
    let err = RapierPlant::new(&model, 1e-4)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        err.contains("`finger_right`") && err.contains("`finger_left`") && err.contains("analytic"),
        "{err}"
    );
    // Locking the fingers leaves no coupling: rapier builds it.
    let locked = model.locked(&[("finger_left", 0.01)]).unwrap();
    assert!(RapierPlant::new(&locked, 1e-4).is_ok());
}
