//! The analytic RK4 plant against energy conservation and the energy balance with friction.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{AnalyticPlant, Plant};
use dynamics::Data;

fn energy(model: &dynamics::Model, data: &mut Data, q: &[f64], dq: &[f64]) -> f64 {
    model.kinetic_energy(data, q, dq).unwrap() + model.potential_energy(data, q).unwrap()
}

#[test]
fn rk4_conserves_energy_without_friction_or_torque() {
    let mut model = crs_a465();
    model.set_damping(&[0.0; 3]).unwrap();
    let mut data = Data::new(&model);
    let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    let (q0, dq0) = ([0.2, 0.9, -0.6], [1.0, -0.5, 2.0]);
    plant.set_state(0.0, &q0, &dq0).unwrap();
    let e0 = energy(&model, &mut data, &q0, &dq0);
    let mut max_rel: f64 = 0.0;
    for _ in 0..5000 {
        plant.step(&[0.0; 3], &[0.0; 3], 1e-3).unwrap();
        let e = energy(&model, &mut data, plant.q(), plant.dq());
        max_rel = max_rel.max(((e - e0) / e0).abs());
    }
    assert!((plant.time() - 5.0).abs() < 1e-9);
    assert!(max_rel < 1e-8, "relative energy drift {max_rel:e}");
    // The arm did move far: this is not a trivially static test.
    assert!((plant.q()[1] - q0[1]).abs() > 0.1);
}

#[test]
fn friction_and_torque_power_balance_the_energy() {
    // dE/dt = dq . (tau + tau_p) - dq^T D dq, integrated by the trapezoidal rule.
    let model = crs_a465();
    let mut data = Data::new(&model);
    let mut plant = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    plant.set_state(0.0, &[0.0, 0.5, 0.5], &[0.0; 3]).unwrap();
    let tau = [1.0, -2.0, 0.5];
    let tau_p = [0.3, 0.1, -0.2];
    let d = model.damping();
    let power = |dq: &[f64]| -> f64 {
        (0..3)
            .map(|i| dq[i] * (tau[i] + tau_p[i]) - d[i] * dq[i] * dq[i])
            .sum()
    };
    let e0 = energy(&model, &mut data, plant.q(), plant.dq());
    let mut work = 0.0;
    let dt = 1e-4;
    for _ in 0..10_000 {
        let p0 = power(plant.dq());
        plant.step(&tau, &tau_p, dt).unwrap();
        work += 0.5 * dt * (p0 + power(plant.dq()));
    }
    let e1 = energy(&model, &mut data, plant.q(), plant.dq());
    assert!(
        ((e1 - e0) - work).abs() < 1e-6 * (1.0 + work.abs()),
        "dE = {} vs work = {work}",
        e1 - e0
    );
}

#[test]
fn bad_steps_are_errors() {
    assert!(AnalyticPlant::new(crs_a465(), 0.0).is_err());
    let mut plant = AnalyticPlant::new(crs_a465(), 1e-4).unwrap();
    assert!(plant.step(&[0.0; 3], &[0.0; 3], f64::NAN).is_err());
    assert!(plant.step(&[0.0; 2], &[0.0; 3], 1e-3).is_err());
    assert!(plant.set_state(0.0, &[0.0; 4], &[0.0; 3]).is_err());
}

/// The bundled 3-DOF CRS A465.
fn crs_a465() -> dynamics::Model {
    dynamics::sample::crs_a465().unwrap()
}
