//! Criterion benches of the dynamics on the 3-DOF CRS A465 (release):
//! `cargo bench -p dynamics --bench dynamics`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::{Data, Model};

#[path = "../../../tests/support/robots.rs"]
mod robots;

fn model() -> Model {
    dynamics::sample::crs_a465().expect("bundled URDF")
}

fn bench(c: &mut Criterion) {
    let model = model();
    let mut data = Data::new(&model);
    let q = [0.1, 0.2, 0.3];
    let dq = [0.4, -0.5, 0.6];
    let ddq = [1.0, -2.0, 3.0];
    let tau = [1.0, 2.0, -1.0];
    c.bench_function("rnea", |b| {
        b.iter(|| {
            model
                .rnea(&mut data, black_box(&q), black_box(&dq), black_box(&ddq))
                .map(|t| t[0])
        })
    });
    c.bench_function("forward_kinematics", |b| {
        b.iter(|| model.forward_kinematics(&mut data, black_box(&q)))
    });
    c.bench_function("crba", |b| {
        b.iter(|| model.crba(&mut data, black_box(&q)).map(|h| h[(0, 0)]))
    });
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            model
                .forward_dynamics(&mut data, black_box(&q), black_box(&dq), black_box(&tau))
                .map(|a| a[0])
        })
    });
    // The trigonometry a 3-joint kinematics pass needs, alone.
    c.bench_function("sin_cos_3", |b| {
        b.iter(|| {
            let q = black_box(&q);
            let (s0, c0) = dynamics::sin_cos(q[0]);
            let (s1, c1) = dynamics::sin_cos(q[1]);
            let (s2, c2) = dynamics::sin_cos(q[2]);
            s0 + c0 + s1 + c1 + s2 + c2
        })
    });
    // Four arguments beyond pi/4 (the reference's sines late in a run), one by one and in lanes.
    let late = [12.3, 25.7, 31.1, 7.9];
    c.bench_function("sin_cos_4_reduced", |b| {
        b.iter(|| {
            let x = black_box(&late);
            let mut acc = 0.0;
            for v in x {
                let (s, c) = dynamics::sin_cos(*v);
                acc += s + c;
            }
            acc
        })
    });
    c.bench_function("sin_cos_lanes4_reduced", |b| {
        b.iter(|| {
            let (s, c) = dynamics::sin_cos4(black_box(&late));
            s[0] + c[0] + s[1] + c[1] + s[2] + c[2] + s[3] + c[3]
        })
    });
    let kernel = dynamics::ChainKernel::<3>::new(&model).unwrap();
    c.bench_function("forward_dynamics_chain_kernel", |b| {
        b.iter(|| {
            kernel
                .forward_dynamics(black_box(&q), black_box(&dq), black_box(&tau))
                .map(|a| a[0])
        })
    });
    // W runs at once: the time of one call for W states (divide by W for the time per state).
    let lanes1 = dynamics::ChainKernelLanes::<3, 1>::new(&kernel);
    let lanes4 = dynamics::ChainKernelLanes::<3, 4>::new(&kernel);
    let lanes8 = dynamics::ChainKernelLanes::<3, 8>::new(&kernel);
    let (q1, dq1, tau1) = (q.map(|x| [x]), dq.map(|x| [x]), tau.map(|x| [x]));
    c.bench_function("forward_dynamics_chain_kernel_lanes1", |b| {
        b.iter(|| {
            lanes1
                .forward_dynamics(black_box(&q1), black_box(&dq1), black_box(&tau1))
                .map(|a| a[0][0])
        })
    });
    let q4 = [
        [0.1, 0.11, 0.12, 0.13],
        [0.2, 0.21, 0.22, 0.23],
        [0.3, 0.31, 0.32, 0.33],
    ];
    let dq4 = [[0.4; 4], [-0.5; 4], [0.6; 4]];
    let tau4 = [[1.0; 4], [2.0; 4], [-1.0; 4]];
    c.bench_function("forward_dynamics_chain_kernel_lanes4", |b| {
        b.iter(|| {
            lanes4
                .forward_dynamics(black_box(&q4), black_box(&dq4), black_box(&tau4))
                .map(|a| a[0][0])
        })
    });
    let closed = dynamics::ClosedFormKernel::<3>::new(&model).unwrap();
    c.bench_function("forward_dynamics_closed_form", |b| {
        b.iter(|| {
            closed
                .forward_dynamics(black_box(&q), black_box(&dq), black_box(&tau))
                .map(|a| a[0])
        })
    });
    // Building the closed form (the fit on 125 grid points and the check at 32 states): paid
    // once per plant, so once per run of a sweep.
    c.bench_function("closed_form_build", |b| {
        b.iter(|| dynamics::ClosedFormKernel::<3>::new(black_box(&model)).map(|k| k.terms()))
    });
    let closed4 = dynamics::ClosedFormLanes::<3, 4>::new(&closed);
    c.bench_function("forward_dynamics_closed_form_lanes4", |b| {
        b.iter(|| {
            closed4
                .forward_dynamics(black_box(&q4), black_box(&dq4), black_box(&tau4))
                .map(|a| a[0][0])
        })
    });
    let q8 = [[0.1; 8], [0.2; 8], [0.3; 8]];
    let dq8 = [[0.4; 8], [-0.5; 8], [0.6; 8]];
    let tau8 = [[1.0; 8], [2.0; 8], [-1.0; 8]];
    c.bench_function("forward_dynamics_chain_kernel_lanes8", |b| {
        b.iter(|| {
            lanes8
                .forward_dynamics(black_box(&q8), black_box(&dq8), black_box(&tau8))
                .map(|a| a[0][0])
        })
    });
    let seven = dynamics::Model::from_urdf_str(&robots::seven_joint_arm()).unwrap();
    let mut data7 = Data::new(&seven);
    let kernel7 = dynamics::ChainKernel::<7>::new(&seven).unwrap();
    let (q7, dq7, tau7) = ([0.1; 7], [0.2; 7], [1.0; 7]);
    c.bench_function("forward_dynamics_7", |b| {
        b.iter(|| {
            seven
                .forward_dynamics(
                    &mut data7,
                    black_box(&q7),
                    black_box(&dq7),
                    black_box(&tau7),
                )
                .map(|a| a[0])
        })
    });
    c.bench_function("forward_dynamics_chain_kernel_7", |b| {
        b.iter(|| {
            kernel7
                .forward_dynamics(black_box(&q7), black_box(&dq7), black_box(&tau7))
                .map(|a| a[0])
        })
    });
    // A humanoid-sized tree (31 joints, five branches): the general path's tree solve, and
    // one state of the model bounds' k_c (the Christoffel tensor's power method).
    let humanoid = dynamics::Model::from_urdf_str(&robots::humanoid()).unwrap();
    let mut data31 = Data::new(&humanoid);
    let (q31, dq31, tau31) = (vec![0.1; 31], vec![0.2; 31], vec![1.0; 31]);
    c.bench_function("forward_dynamics_humanoid_31", |b| {
        b.iter(|| {
            humanoid
                .forward_dynamics(
                    &mut data31,
                    black_box(&q31),
                    black_box(&dq31),
                    black_box(&tau31),
                )
                .map(|a| a[0])
        })
    });
    c.bench_function("coriolis_norm_humanoid_31", |b| {
        b.iter(|| humanoid.coriolis_norm(&mut data31, black_box(&q31)))
    });
    c.bench_function("coriolis_matrix", |b| {
        b.iter(|| {
            model
                .coriolis_matrix(&mut data, black_box(&q), black_box(&dq))
                .map(|m| m[(0, 0)])
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
