//! The fixed-size chain kernel against the general path: two formulations of model (1)
//! (world-frame algorithms, body-frame composite-rigid-body recursions; the articulated-body
//! algorithm, a third, is the crate's unit test) agree on ddq at random
//! states of the bundled arm and of the 7-joint test arm (rotated frames, a general axis, a
//! continuous and a prismatic joint, damping, armature); the kernel refuses trees and chains of
//! another length.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Rng, lane_states, q_in_range, robots, test_models};
use dynamics::{ChainKernel, Data, Model};

fn check<const N: usize>(model: &Model, seed: u64) {
    let kernel = ChainKernel::<N>::new(model).expect("a chain of N joints");
    assert_eq!(
        kernel.is_axis_aligned(),
        matches!(model.name(), "crs_a465" | "massless_hip"),
        "{}",
        model.name()
    );
    let mut data = Data::new(model);
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let q = q_in_range(model, &mut rng, (-3.0, 3.0));
        let dq: Vec<f64> = (0..N).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let tau: Vec<f64> = (0..N).map(|_| rng.uniform(-20.0, 20.0)).collect();
        let general = model
            .forward_dynamics(&mut data, &q, &dq, &tau)
            .unwrap()
            .to_vec();
        let (qa, dqa, taua): ([f64; N], [f64; N], [f64; N]) = (
            q.clone().try_into().unwrap(),
            dq.clone().try_into().unwrap(),
            tau.try_into().unwrap(),
        );
        let fixed = kernel.forward_dynamics(&qa, &dqa, &taua).unwrap();
        let scale = general.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in fixed.iter().zip(&general) {
            worst = worst.max((a - b).abs() / scale);
        }
        // The bias C dq + g alone, against the general RNEA at zero acceleration.
        let general_bias = model.bias(&mut data, &q, &dq).unwrap().to_vec();
        let fixed_bias = kernel.bias(&qa, &dqa);
        let scale = general_bias.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in fixed_bias.iter().zip(&general_bias) {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    assert!(
        worst < 1e-11,
        "{}: largest relative difference {worst:e}",
        model.name()
    );
}

#[test]
fn the_kernel_agrees_with_the_general_forward_dynamics() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    check::<3>(&a465, 1);
    let mut with_armature = a465.clone();
    with_armature.set_armature(&[0.2, 0.1, 0.05]).unwrap();
    check::<3>(&with_armature, 2);
    // Every chain among the test robots (the 7-joint arm: rotated frames, a general axis, a
    // continuous and a prismatic joint, damping; the leg: two massless hip links).
    let mut chains = 0;
    for (name, model) in test_models() {
        if model.is_chain() {
            chains += 1;
            match model.dof() {
                3 => check::<3>(&model, 3),
                4 => check::<4>(&model, 5),
                7 => check::<7>(&model, 4),
                n => panic!("{name}: a chain of {n} joints has no case here"),
            }
        }
    }
    assert_eq!(chains, 3);
}

#[test]
fn the_kernel_is_only_for_chains_of_its_size() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    assert!(ChainKernel::<2>::new(&a465).is_none());
    assert!(ChainKernel::<4>::new(&a465).is_none());
    let tree = Model::from_urdf_str(&robots::branching_tree()).unwrap();
    assert!(!tree.is_chain());
    macro_rules! none_for {
        ($($n:literal),*) => { $( assert!(ChainKernel::<$n>::new(&tree).is_none()); )* };
    }
    none_for!(1, 2, 3, 4, 5, 6, 7, 8);
}

/// Four states at once in the lanes give, lane by lane, the scalar kernel's accelerations: on
/// the A465 and on the 7-joint arm (general rotations and a prismatic joint), bit for bit (the
/// same IEEE operations in the same order), which is what makes a batched sweep's rows equal
/// its runs made one by one.
#[test]
fn lanes_give_each_state_the_scalar_kernels_accelerations() {
    fn check<const N: usize>(model: &Model, seed: u64) {
        let kernel = ChainKernel::<N>::new(model).unwrap();
        let mut rng = Rng::new(seed);
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let (q, dq, tau) = lane_states::<N>(model, &mut rng, 2.0);
            let lanes = kernel.forward_dynamics_lanes::<4>(&q, &dq, &tau).unwrap();
            for k in 0..4 {
                let one = kernel
                    .forward_dynamics(
                        &std::array::from_fn(|i| q[i][k]),
                        &std::array::from_fn(|i| dq[i][k]),
                        &std::array::from_fn(|i| tau[i][k]),
                    )
                    .unwrap();
                let scale = one.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                for i in 0..N {
                    worst = worst.max((lanes[i][k] - one[i]).abs() / scale);
                }
            }
        }
        assert!(worst == 0.0, "{}: lanes differ by {worst:e}", model.name());
    }
    check::<3>(&dynamics::sample::crs_a465().unwrap(), 7);
    check::<7>(
        &Model::from_urdf_str(&robots::seven_joint_arm()).unwrap(),
        8,
    );
}

/// Lanes of four models of one structure (scaled inertias, a payload, scaled friction, with
/// armature): each lane is its own model's scalar kernel, bit for bit; a model of another
/// structure cannot take a lane.
#[test]
fn lanes_of_different_models_give_each_models_bits() {
    let a465 = dynamics::sample::crs_a465().unwrap();
    let mut with_armature = a465.with_scaled_inertia(0.8).unwrap();
    with_armature.set_armature(&[0.2, 0.1, 0.05]).unwrap();
    let models = [
        a465.with_scaled_inertia(1.6).unwrap(),
        a465.with_payload(2, 3.0, nalgebra::Vector3::new(0.05, 0.0, 0.02))
            .unwrap(),
        a465.with_scaled_damping(2.0).unwrap(),
        with_armature,
    ];
    let kernels: Vec<ChainKernel<3>> = models
        .iter()
        .map(|m| ChainKernel::<3>::new(m).unwrap())
        .collect();
    let mut lanes = dynamics::ChainKernelLanes::<3, 4>::new(&ChainKernel::new(&a465).unwrap());
    for (k, kernel) in kernels.iter().enumerate() {
        assert!(lanes.set_lane(k, kernel));
    }
    let mut moved = a465.clone();
    moved
        .set_gravity(nalgebra::Vector3::new(0.0, 0.0, -3.7))
        .unwrap();
    assert!(!lanes.set_lane(0, &ChainKernel::new(&moved).unwrap()));
    assert!(!lanes.set_lane(4, &kernels[0]));
    let mut rng = Rng::new(21);
    for _ in 0..50 {
        let (q, dq, tau) = lane_states::<3>(&a465, &mut rng, 2.0);
        let batched = lanes.forward_dynamics(&q, &dq, &tau).unwrap();
        for (k, kernel) in kernels.iter().enumerate() {
            let one = kernel
                .forward_dynamics(
                    &std::array::from_fn(|i| q[i][k]),
                    &std::array::from_fn(|i| dq[i][k]),
                    &std::array::from_fn(|i| tau[i][k]),
                )
                .unwrap();
            for i in 0..3 {
                assert_eq!(
                    batched[i][k].to_bits(),
                    one[i].to_bits(),
                    "lane {k}, joint {i}"
                );
            }
        }
    }
}
