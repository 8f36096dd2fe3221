//! Criterion benches of the dynamics on the 3-DOF CRS A465 (release):
//! `cargo bench -p control --bench dynamics`.

use std::hint::black_box;

use control::{AnalyticPlant, Data, Model, Plant};
use criterion::{Criterion, criterion_group, criterion_main};

fn model() -> Model {
    Model::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/crs_a465/crs_a465.urdf"
    ))
    .expect("bundled URDF")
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
    c.bench_function("coriolis_matrix", |b| {
        b.iter(|| {
            model
                .coriolis_matrix(&mut data, black_box(&q), black_box(&dq))
                .map(|m| m[(0, 0)])
        })
    });
    // One RK4 step of 25 us: four forward-dynamics evaluations.
    let mut plant = AnalyticPlant::new(model.clone(), 25e-6).expect("plant");
    plant.set_state(0.0, &q, &dq).expect("state");
    c.bench_function("rk4_step_25us", |b| {
        b.iter(|| plant.step(black_box(&tau), black_box(&[0.0; 3]), 25e-6))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
