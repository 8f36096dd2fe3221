//! Nonsingular terminal SMC against Feng, Yu and Man's settling time: started on the surface
//! with the exact model, the error reaches zero at p |e0|^(1 - q/p) / ((p - q) beta^(q/p)),
//! computed here from the surface's differential equation, not from the law.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod support;

use control::laws::ntsmc::{Ntsmc, NtsmcSpec};
use control::{Perturbation, Trajectory};
use support::{controller, run, slider};

#[test]
fn the_error_reaches_zero_at_the_terminal_settling_time() {
    let (beta, p, q, e0) = (10.0f64, 5.0, 3.0, 0.1f64);
    let model = slider(2.0, 1e3);
    let spec = NtsmcSpec {
        beta: beta.into(),
        p,
        q,
        k: 0.5.into(),
    };
    // On s = 0: de = -(beta e)^(q/p); d(e^(1 - q/p))/dt = -(1 - q/p) beta^(q/p), so e
    // reaches zero at e0^(1 - q/p) / ((1 - q/p) beta^(q/p)).
    let settle = e0.powf(1.0 - q / p) / ((1.0 - q / p) * beta.powf(q / p));
    assert!((control::laws::ntsmc::settling_time(e0, beta, p, q) - settle).abs() < 1e-12);
    let de0 = -(beta * e0).powf(q / p);
    let mut c = controller::<Ntsmc>(&spec, &model);
    let rec = run(
        &model,
        &mut c,
        Trajectory::Constant { q: vec![0.0] },
        Perturbation::default(),
        vec![e0],
        vec![de0],
        2.0 * settle,
        1e-5,
    );
    let at = |t: f64| {
        let k = rec.t.iter().position(|x| *x >= t).unwrap();
        rec.e[k]
    };
    // The surface's solution, e(t) = (e0^(1 - q/p) - (1 - q/p) beta^(q/p) t)^(p / (p - q)).
    for f in [0.25, 0.5, 0.75, 0.9] {
        let t = f * settle;
        let truth = (e0.powf(1.0 - q / p) - (1.0 - q / p) * beta.powf(q / p) * t).powf(p / (p - q));
        let e = at(t);
        assert!(
            (e - truth).abs() < 1e-3 * e0,
            "at {f} of the settling time {settle} s: e {e}, the surface's {truth}"
        );
    }
    let after = rec
        .t
        .iter()
        .zip(&rec.e)
        .filter(|(t, _)| **t >= 1.05 * settle)
        .fold(0.0f64, |m, (_, e)| m.max(e.abs()));
    assert!(after < 1e-4 * e0, "|e| after the settling time: {after}");
}

/// NTSMC's torque is bounded in e (its switching term is k sign(s)), so an absurd start does
/// not trip the speed limit: the run must still end as diverged, at the position bound, not
/// complete with metrics that overflow.
#[test]
fn an_absurd_start_is_a_divergence_not_a_complete_run() {
    let model = slider(2.0, 1e3);
    let spec = NtsmcSpec {
        beta: 10.0.into(),
        p: 5.0,
        q: 3.0,
        k: 0.5.into(),
    };
    let mut c = controller::<Ntsmc>(&spec, &model);
    let mut plant = control::AnalyticPlant::new(model.clone(), 1e-4).unwrap();
    let task = control::TrackingTask {
        trajectory: Trajectory::Constant { q: vec![0.0] },
        perturbation: Perturbation::default(),
        q0: vec![-1e200],
        dq0: vec![0.0],
    };
    let config = control::SimulationConfig {
        duration: 0.01,
        control_period: 1e-3,
        ..control::SimulationConfig::default()
    };
    let run = control::simulate(
        &mut plant,
        &mut c,
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    match run.stop {
        Some(control::SimulationError::Diverged { reason, .. }) => {
            assert!(reason.contains("position"), "{reason}")
        }
        other => panic!("expected a divergence at the position bound: {other:?}"),
    }
}
