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

#[test]
fn a_step_far_shorter_than_the_duration_is_an_error_not_an_endless_loop() {
    // 1e-300 s steps over 1 ms: 10^297 substeps. Refused at once, with the figures.
    let mut plant = AnalyticPlant::new(crs_a465(), 1e-300).unwrap();
    match plant.step(&[0.0; 3], &[0.0; 3], 1e-3) {
        Err(control::PlantError::TooManySubsteps { substeps, .. }) => assert!(substeps > 1e296),
        other => panic!("expected TooManySubsteps, got {other:?}"),
    }
    // The bound itself: 10^7 substeps is allowed, one more is not.
    assert_eq!(control::substeps(1.0, 1e-7).unwrap(), 10_000_000);
    assert!(control::substeps(1.0, 0.99e-7).is_err());
    assert_eq!(control::substeps(1e-3, 25e-6).unwrap(), 40);
    assert_eq!(control::substeps(1e-3, 1.0).unwrap(), 1);
}

#[test]
fn a_run_of_more_than_10_to_the_12_control_samples_is_refused_before_it_starts() {
    use control::{LawSpec, SimulationConfig, TrackingTask, Trajectory};
    let model = crs_a465();
    let mut plant = AnalyticPlant::new(model.clone(), 1e-3).unwrap();
    let mut controller = LawSpec::default_for("pd_gravity")
        .unwrap()
        .check(3)
        .unwrap()
        .build(&model)
        .unwrap();
    let task = TrackingTask {
        trajectory: Trajectory::Constant { q: vec![0.0; 3] },
        perturbation: Default::default(),
        q0: vec![0.0; 3],
        dq0: vec![0.0; 3],
    };
    let config = SimulationConfig {
        duration: 1e10,
        control_period: 1e-3,
        ..SimulationConfig::default()
    };
    let started = std::time::Instant::now();
    let e = control::simulate(
        &mut plant,
        controller.as_mut(),
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(e.to_string().contains("10^12"), "{e}");
    assert!(started.elapsed().as_secs_f64() < 1.0);
}

/// The bundled 3-DOF CRS A465.
fn crs_a465() -> dynamics::Model {
    dynamics::sample::crs_a465().unwrap()
}

/// The closed form, the fixed-size chain kernel and the general forward dynamics integrate the
/// same motion: 1 s of the arm under friction, a torque and gravity from the same state, all
/// RK4 at 25 us, agree to rounding (the three compute model (1) by different formulations).
#[test]
fn the_fixed_size_plants_follow_the_general_plant() {
    let model = dynamics::sample::crs_a465().unwrap();
    let mut closed = AnalyticPlant::new(model.clone(), 25e-6).unwrap();
    let mut chain = AnalyticPlant::new_chain_kernel(model.clone(), 25e-6).unwrap();
    let mut general = AnalyticPlant::new_general(model, 25e-6).unwrap();
    assert!(closed.uses_closed_form() && !closed.uses_chain_kernel());
    // The arm's pattern is compiled in: this test follows the compiled sums.
    assert!(closed.uses_compiled_closed_form() && !chain.uses_compiled_closed_form());
    assert!(chain.uses_chain_kernel() && !chain.uses_closed_form());
    assert!(!general.uses_chain_kernel() && !general.uses_closed_form());
    let (q0, dq0) = ([0.3, -0.4, 0.9], [1.0, -0.5, 0.2]);
    for plant in [&mut closed, &mut chain, &mut general] {
        plant.set_state(0.0, &q0, &dq0).unwrap();
    }
    let mut worst: f64 = 0.0;
    for k in 0..20_000 {
        let t = k as f64 * 50e-6;
        let tau = [2.0 * t.sin(), 5.0 * (2.0 * t).cos(), -1.0];
        for plant in [&mut closed, &mut chain, &mut general] {
            plant.step(&tau, &[0.0; 3], 50e-6).unwrap();
        }
        for fixed in [&closed, &chain] {
            for (a, b) in fixed
                .q()
                .iter()
                .zip(general.q())
                .chain(fixed.dq().iter().zip(general.dq()))
            {
                worst = worst.max((a - b).abs());
            }
        }
    }
    // The arm swung: the comparison is not of a state at rest.
    assert!((closed.q()[1] - q0[1]).abs() > 0.1);
    assert!(worst < 1e-9, "largest difference {worst:e}");
}
