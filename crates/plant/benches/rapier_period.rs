//! One 50 us control period of the paper scenario on the rapier plant, at its scenario step
//! (50 us: one rapier step) and at 25 us (two): `cargo bench -p plant --bench rapier_period`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use control::Plant;
use criterion::{Criterion, criterion_group, criterion_main};
use plant::RapierPlant;

fn bench(c: &mut Criterion) {
    let model = dynamics::sample::crs_a465().expect("bundled URDF");
    for (name, step) in [
        ("rapier_period_50us_step_50us", 50e-6),
        ("rapier_period_50us_step_25us", 25e-6),
    ] {
        let mut plant = RapierPlant::new(&model, step).expect("plant");
        plant
            .set_state(0.0, &[0.1, 0.4, 0.7], &[0.3, -0.2, 0.1])
            .expect("state");
        c.bench_function(name, |b| {
            b.iter(|| plant.step(black_box(&[1.0, 20.0, 5.0]), black_box(&[0.0; 3]), 50e-6))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
