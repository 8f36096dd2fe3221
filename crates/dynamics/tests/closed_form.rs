//! The closed-form dynamics against the recursive algorithms: on the bundled arm and on small
//! models cut from the test robots (rotated frames, a general axis, a continuous and a
//! prismatic joint, damping, armature, a tree), ddq and C dq + g agree with the general path
//! at random states to rounding; the lanes give each lane its own model's bits; models beyond
//! the closed form's size are refused.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Rng, lane_states, q_in_range, robots};
use dynamics::{ClosedFormKernel, ClosedFormLanes, Data, Model};

/// The largest difference from the general path, relative to each result's largest entry.
fn worst_difference<const N: usize>(model: &Model, seed: u64) -> f64 {
    let kernel = ClosedFormKernel::<N>::with_max_terms(model, 5000).expect("a closed form");
    let mut data = Data::new(model);
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let q = q_in_range(model, &mut rng, (-3.0, 3.0));
        let dq: Vec<f64> = (0..N).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let tau: Vec<f64> = (0..N).map(|_| rng.uniform(-20.0, 20.0)).collect();
        let general = model
            .forward_dynamics(&mut data, &q, &dq, &tau)
            .unwrap()
            .to_vec();
        let (qa, dqa, taua) = (
            q.clone().try_into().unwrap(),
            dq.clone().try_into().unwrap(),
            tau.try_into().unwrap(),
        );
        let closed = kernel.forward_dynamics(&qa, &dqa, &taua).unwrap();
        let scale = general.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in closed.iter().zip(&general) {
            worst = worst.max((a - b).abs() / scale);
        }
        let general_bias = model.bias(&mut data, &q, &dq).unwrap().to_vec();
        let closed_bias = kernel.bias(&qa, &dqa);
        let scale = general_bias.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in closed_bias.iter().zip(&general_bias) {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    worst
}

/// The branching test robot's lift and left arm (a prismatic joint under a branch), its other
/// joints locked at 0.1.
fn tree_branch() -> Model {
    let tree = Model::from_urdf_str(&robots::branching_tree()).unwrap();
    let keep = ["lift", "left_yaw", "left_pitch", "left_elbow"];
    let lock: Vec<(String, f64)> = tree
        .joints()
        .iter()
        .filter(|j| !keep.contains(&j.name.as_str()))
        .map(|j| (j.name.clone(), 0.1))
        .collect();
    tree.locked(&lock).unwrap()
}

fn seven_joint_arm() -> Model {
    Model::from_urdf_str(&robots::seven_joint_arm()).unwrap()
}

#[test]
fn the_closed_form_agrees_with_the_general_forward_dynamics() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let worst = worst_difference::<3>(&a465, 1);
    assert!(worst < 1e-12, "crs_a465: {worst:e}");
    let mut with_armature = a465
        .with_payload(2, 2.5, nalgebra::Vector3::new(0.03, -0.02, 0.1))
        .unwrap();
    with_armature.set_armature(&[0.2, 0.1, 0.05]).unwrap();
    let worst = worst_difference::<3>(&with_armature, 2);
    assert!(
        worst < 1e-12,
        "crs_a465 with payload and armature: {worst:e}"
    );
    // One and two joints (the other solves): the A465 with its waist, or waist and shoulder,
    // locked.
    let two = a465.locked(&[("waist", 0.4)]).unwrap();
    let worst = worst_difference::<2>(&two, 6);
    assert!(worst < 1e-12, "shoulder and elbow: {worst:e}");
    let one = a465.locked(&[("waist", 0.4), ("shoulder", -0.3)]).unwrap();
    let worst = worst_difference::<1>(&one, 7);
    assert!(worst < 1e-12, "elbow alone: {worst:e}");
    // The 7-joint arm's first four joints (revolute z, revolute y in a rotated frame, a
    // continuous joint about a general axis, a prismatic joint), its wrist locked.
    let arm = seven_joint_arm();
    let four = arm
        .locked(&[("j5", 0.3), ("j6", -0.4), ("j7", 0.2)])
        .unwrap();
    assert!(
        ClosedFormKernel::<4>::new(&four).is_none(),
        "a dense form is refused"
    );
    let worst = worst_difference::<4>(&four, 3);
    assert!(worst < 1e-11, "four joints of the 7-joint arm: {worst:e}");
    let three = arm
        .locked(&[("j1", 0.2), ("j4", 0.05), ("j5", 0.3), ("j6", -0.4)])
        .unwrap();
    let worst = worst_difference::<3>(&three, 4);
    assert!(worst < 1e-11, "j2, j3, j7 of the 7-joint arm: {worst:e}");
    // A tree: the branching robot's lift and left arm (a prismatic joint under a branch).
    let branch = tree_branch();
    assert_eq!(branch.dof(), 4);
    let worst = worst_difference::<4>(&branch, 5);
    assert!(worst < 1e-11, "four joints of the tree: {worst:e}");
}

#[test]
fn the_closed_form_is_refused_beyond_its_size() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    assert!(ClosedFormKernel::<2>::new(&a465).is_none());
    assert!(ClosedFormKernel::<4>::new(&a465).is_none());
    assert!(ClosedFormKernel::<7>::new(&seven_joint_arm()).is_none());
    let kernel = ClosedFormKernel::<3>::new(&a465).unwrap();
    assert!(kernel.terms() <= dynamics::MAX_CLOSED_FORM_TERMS);
}

/// Lanes of four models with one pattern of terms (scaled inertias, scaled friction, armature,
/// another gravity): each lane is its own model's closed form, bit for bit; a model with
/// another pattern cannot take a lane.
#[test]
fn closed_form_lanes_give_each_models_bits() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let mut with_armature = a465.with_scaled_inertia(0.8).unwrap();
    with_armature.set_armature(&[0.2, 0.1, 0.05]).unwrap();
    let mut moon = a465.clone();
    moon.set_gravity(nalgebra::Vector3::new(0.0, 0.0, -1.62))
        .unwrap();
    let models = [
        a465.with_scaled_inertia(1.6).unwrap(),
        moon,
        a465.with_scaled_damping(2.0).unwrap(),
        with_armature,
    ];
    let kernels: Vec<ClosedFormKernel<3>> = models
        .iter()
        .map(|m| ClosedFormKernel::<3>::new(m).unwrap())
        .collect();
    let mut lanes = ClosedFormLanes::<3, 4>::new(&ClosedFormKernel::new(&a465).unwrap());
    for (k, kernel) in kernels.iter().enumerate() {
        assert!(lanes.set_lane(k, kernel), "lane {k}");
    }
    assert!(!lanes.set_lane(4, &kernels[0]));
    // Gravity along the first joint's axis no longer: more terms, another pattern.
    let mut tilted = a465.clone();
    tilted
        .set_gravity(nalgebra::Vector3::new(1.0, 0.0, -9.7))
        .unwrap();
    let tilted = ClosedFormKernel::<3>::new(&tilted).unwrap();
    assert!(tilted.terms() > kernels[0].terms());
    assert!(!lanes.set_lane(0, &tilted));
    let mut rng = Rng::new(21);
    for _ in 0..50 {
        let (q, dq, tau) = lane_states::<3>(&a465, &mut rng, 3.0);
        let batched = lanes.forward_dynamics(&q, &dq, &tau).unwrap();
        let batched_bias = lanes.bias(&q, &dq);
        // The trait's methods take the caller's instruction set (baseline code here), the
        // inherent ones choose AVX2 where the CPU has it: the same bits.
        use dynamics::FixedDynamicsLanes;
        let by_trait = FixedDynamicsLanes::forward_dynamics(&lanes, &q, &dq, &tau).unwrap();
        let angles = FixedDynamicsLanes::angles(&lanes, &q);
        let at = FixedDynamicsLanes::forward_dynamics_at(&lanes, &angles, &q, &dq, &tau).unwrap();
        assert_eq!(
            by_trait.map(|x| x.map(f64::to_bits)),
            batched.map(|x| x.map(f64::to_bits))
        );
        assert_eq!(
            at.map(|x| x.map(f64::to_bits)),
            batched.map(|x| x.map(f64::to_bits))
        );
        for (k, kernel) in kernels.iter().enumerate() {
            let (qk, dqk, tauk) = (
                std::array::from_fn(|i| q[i][k]),
                std::array::from_fn(|i| dq[i][k]),
                std::array::from_fn(|i| tau[i][k]),
            );
            let one = kernel.forward_dynamics(&qk, &dqk, &tauk).unwrap();
            let bias = kernel.bias(&qk, &dqk);
            for i in 0..3 {
                assert!(
                    batched[i][k].to_bits() == one[i].to_bits(),
                    "lane {k} joint {i}"
                );
                assert!(
                    batched_bias[i][k].to_bits() == bias[i].to_bits(),
                    "lane {k} joint {i}"
                );
            }
        }
    }
}

/// A non-finite angle that the terms depend on makes H's leading minors NaN: the solve reports
/// the failing pivot instead of returning NaN accelerations. The A465's waist angle enters no
/// term, so a NaN there changes nothing (the plants check the state before any forward
/// dynamics).
#[test]
fn a_nan_angle_is_reported_by_the_solve() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let kernel = ClosedFormKernel::<3>::new(&a465).unwrap();
    let waist = kernel.forward_dynamics(&[f64::NAN, 0.0, 0.0], &[0.0; 3], &[0.0; 3]);
    assert!(waist.is_ok_and(|a| a.iter().all(|v| v.is_finite())));
    let shoulder = kernel.forward_dynamics(&[0.0, f64::NAN, 0.0], &[0.0; 3], &[0.0; 3]);
    assert!(matches!(shoulder, Err((_, v)) if v.is_nan()));
}

/// Angles carried by angle addition agree with the sines and cosines computed anew: to a few
/// ulps for the small moves of an RK4 stage (|delta| <= 1e-3 rad), exactly (`sin_cos`) beyond;
/// and the forward dynamics at the carried angles agrees with the one that computes them.
#[test]
fn carried_angles_agree_with_angles_computed_anew() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let kernel = ClosedFormKernel::<3>::new(&a465).unwrap();
    let mut rng = Rng::new(33);
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let q0 = q_in_range(&a465, &mut rng, (-3.0, 3.0));
        let q0: [f64; 3] = q0.try_into().unwrap();
        // Small moves mostly, some beyond the series' range.
        let scale = if k % 10 == 0 { 0.5 } else { 1e-3 };
        let delta: [f64; 3] = std::array::from_fn(|_| rng.uniform(-scale, scale));
        let q: [f64; 3] = std::array::from_fn(|i| q0[i] + delta[i]);
        let moved = kernel.angles_moved(&kernel.angles(&q0), &delta, &q);
        let anew = kernel.angles(&q);
        let dq = [0.7, -1.1, 0.4];
        let tau = [3.0, -8.0, 2.0];
        let a = kernel.forward_dynamics_at(&moved, &q, &dq, &tau).unwrap();
        let b = kernel.forward_dynamics(&q, &dq, &tau).unwrap();
        let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for i in 0..3 {
            worst = worst.max((a[i] - b[i]).abs() / scale);
        }
        if delta.iter().all(|d| d.abs() > 1e-3) {
            assert_eq!(moved, anew, "beyond 1e-3 rad the angles are computed anew");
        }
    }
    assert!(worst < 1e-13, "largest relative difference {worst:e}");
}

/// Carried angles in lanes, some lanes near and some beyond the series' range: each lane is the
/// single kernel's bits, and so is the forward dynamics at them.
#[test]
fn carried_angles_in_lanes_give_each_lanes_bits() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let kernel = ClosedFormKernel::<3>::new(&a465).unwrap();
    let lanes = ClosedFormLanes::<3, 4>::new(&kernel);
    let mut rng = Rng::new(44);
    for _ in 0..200 {
        let mut q0 = [[0.0; 4]; 3];
        let mut delta = [[0.0; 4]; 3];
        let mut q = [[0.0; 4]; 3];
        let dq = [[0.5; 4], [-0.3; 4], [0.9; 4]];
        let tau = [[1.0; 4], [-2.0; 4], [0.5; 4]];
        for l in 0..4 {
            let scale = if l == 2 { 0.3 } else { 2e-3 };
            for i in 0..3 {
                q0[i][l] = rng.uniform(-3.0, 3.0);
                delta[i][l] = rng.uniform(-scale, scale);
                q[i][l] = q0[i][l] + delta[i][l];
            }
        }
        let moved = lanes.angles_moved(&lanes.angles(&q0), &delta, &q);
        let batched = lanes.forward_dynamics_at(&moved, &q, &dq, &tau).unwrap();
        for l in 0..4 {
            let at = |v: &[[f64; 4]; 3]| std::array::from_fn(|i| v[i][l]);
            let one_moved = kernel.angles_moved(&kernel.angles(&at(&q0)), &at(&delta), &at(&q));
            let one = kernel
                .forward_dynamics_at(&one_moved, &at(&q), &at(&dq), &at(&tau))
                .unwrap();
            for i in 0..3 {
                assert!(
                    batched[i][l].to_bits() == one[i].to_bits(),
                    "lane {l} joint {i}"
                );
            }
        }
    }
}

/// The terms at a state (`state_terms`), finished later (`forward_dynamics_from`), are the
/// forward dynamics' bits there, and their bias is `bias`'s bits; their H is the CRBA's to
/// rounding; on models of one to four joints (the A465, two of its joints, the tree's four
/// with a prismatic joint).
#[test]
fn state_terms_finish_to_the_forward_dynamics_bits() {
    fn check<const N: usize>(model: &Model, seed: u64) {
        let kernel = ClosedFormKernel::<N>::with_max_terms(model, 5000).expect("a closed form");
        let mut data = Data::new(model);
        let mut rng = Rng::new(seed);
        for _ in 0..200 {
            let q: [f64; N] = q_in_range(model, &mut rng, (-3.0, 3.0)).try_into().unwrap();
            let dq: [f64; N] = std::array::from_fn(|_| rng.uniform(-3.0, 3.0));
            let tau: [f64; N] = std::array::from_fn(|_| rng.uniform(-20.0, 20.0));
            let mut terms = dynamics::StateTerms::default();
            kernel.state_terms(&q, &dq, &mut terms);
            assert_eq!(terms.dof(), N);
            let from = kernel.forward_dynamics_from(&terms, &q, &dq, &tau).unwrap();
            let whole = kernel.forward_dynamics(&q, &dq, &tau).unwrap();
            assert_eq!(
                from.map(f64::to_bits),
                whole.map(f64::to_bits),
                "{}",
                model.name()
            );
            let bias = kernel.bias(&q, &dq);
            assert_eq!(terms.bias(), &bias[..]);
            assert_eq!(kernel.terms_angles(&terms), kernel.angles(&q));
            let h = model.crba(&mut data, &q).unwrap();
            let scale = (0..N).fold(1.0_f64, |m, i| m.max(h[(i, i)].abs()));
            for i in 0..N {
                for j in 0..N {
                    let entry = terms.mass_matrix_entry(i, j).unwrap();
                    // The CRBA's H includes the armature; the terms' does not.
                    let expected = h[(i, j)]
                        - if i == j {
                            model.joints()[i].armature
                        } else {
                            0.0
                        };
                    assert!((entry - expected).abs() <= 1e-12 * scale, "H[{i}][{j}]");
                }
            }
            assert_eq!(terms.mass_matrix_entry(N, 0), None);
        }
    }
    let a465 = dynamics::sample::crs_a465().unwrap();
    check::<3>(&a465, 40);
    let mut with_armature = a465.clone();
    with_armature.set_armature(&[0.2, 0.1, 0.05]).unwrap();
    check::<3>(&with_armature, 41);
    check::<2>(&a465.locked(&[("waist", 0.4)]).unwrap(), 42);
    check::<1>(
        &a465.locked(&[("waist", 0.4), ("shoulder", -0.3)]).unwrap(),
        43,
    );
    check::<4>(&tree_branch(), 44);
}

/// `same_terms`: kernels of one model, or of models that differ only in friction (which is
/// in neither H's terms nor the bias), compute the same terms; a payload changes them.
#[test]
fn same_terms_tells_models_with_the_same_bias_apart() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let kernel = ClosedFormKernel::<3>::new(&a465).unwrap();
    assert!(kernel.same_terms(&ClosedFormKernel::<3>::new(&a465.clone()).unwrap()));
    let friction = ClosedFormKernel::<3>::new(&a465.with_scaled_damping(3.0).unwrap()).unwrap();
    assert!(kernel.same_terms(&friction));
    assert_ne!(
        kernel, friction,
        "the friction is in the kernel, not in its terms"
    );
    let payload = a465
        .with_payload(2, 0.5, nalgebra::Vector3::new(0.0, 0.0, 0.1))
        .unwrap();
    let payload = ClosedFormKernel::<3>::new(&payload).unwrap();
    assert!(!kernel.same_terms(&payload));
    let (q, dq) = ([0.1, 0.2, 0.3], [0.4, -0.5, 0.6]);
    assert_ne!(kernel.bias(&q, &dq), payload.bias(&q, &dq));
}

/// The compiled-in evaluation of the bundled arm's pattern is what the generator writes for
/// that arm now (a change to the fit or to the generator that would make it stale fails here).
#[test]
fn compiled_patterns_are_current() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let model = Model::from_urdf_file(format!("{root}/assets/crs_a465/crs_a465.urdf")).unwrap();
    let kernel = ClosedFormKernel::<3>::new(&model).unwrap();
    assert!(kernel.is_compiled());
    let source = kernel.evaluation_source("`assets/crs_a465/crs_a465.urdf`");
    let file = include_str!("../src/closed_form/compiled/crs_a465.rs");
    assert!(
        source == file,
        "src/closed_form/compiled/crs_a465.rs is stale; write it again: cargo run --release \
         --example closed_form_source -- assets/crs_a465/crs_a465.urdf > \
         crates/dynamics/src/closed_form/compiled/crs_a465.rs"
    );
}
