//! The PID against a pendulum's closed-form equilibrium (the integral removes the gravity
//! offset that the PD part leaves), its anti-windup against its definition, and its reset.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::laws::pid::{Pid, PidSpec};
use control::{
    AnalyticPlant, Controller, Law, LawController, Reference, SimulationConfig, TrackingTask,
    Trajectory, simulate,
};
use dynamics::Model;

mod support;
use support::{MGL, pendulum};

fn pid(model: &Model, kp: f64, ki: f64, kd: f64) -> LawController<Pid> {
    let spec = PidSpec {
        kp: kp.into(),
        ki: ki.into(),
        kd: kd.into(),
    };
    let law = Pid::new(Pid::parse(&spec, 1).unwrap(), model).unwrap();
    LawController::new(law, 1)
}

/// Holds q_d = 0.5 rad for 20 s from rest at 0.4 rad; the final error.
fn hold(model: &Model, controller: &mut dyn Controller) -> f64 {
    let mut plant = AnalyticPlant::new(model.clone(), 1e-4).unwrap();
    let task = TrackingTask {
        trajectory: Trajectory::Constant { q: vec![0.5] },
        perturbation: Default::default(),
        q0: vec![0.4],
        dq0: vec![0.0],
    };
    let config = SimulationConfig {
        duration: 20.0,
        control_period: 1e-3,
        transient_end: 19.0,
        ..SimulationConfig::default()
    };
    let run = simulate(
        &mut plant,
        controller,
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
    .completed()
    .unwrap();
    let e = &run.recording.e;
    e[e.len() - 1]
}

/// Without the integral (Ki = 0) the pendulum settles where Kp e + m g l sin(q_d + e) = 0
/// (solved here by Newton's method); with it, the error goes to zero.
#[test]
fn the_integral_removes_the_offset_the_pd_part_leaves() {
    let model = pendulum(100.0);
    let (kp, kd) = (40.0, 4.0);
    let mut e: f64 = 0.0;
    for _ in 0..50 {
        let f = kp * e + MGL * (0.5 + e).sin();
        let df = kp + MGL * (0.5 + e).cos();
        e -= f / df;
    }
    assert!(e < -0.02, "the offset is visible: {e}");
    let pd = hold(&model, &mut pid(&model, kp, 0.0, kd));
    assert!(
        (pd - e).abs() < 1e-6,
        "PD settles at {pd}, the equilibrium is {e}"
    );
    let full = hold(&model, &mut pid(&model, kp, 40.0, kd));
    assert!(full.abs() < 1e-6, "PID leaves {full} rad");
}

/// Beyond the rated effort the integral is held (the torque does not move between samples of
/// the same state); within it, each sample moves the torque by -Ki e T, the rectangle rule.
#[test]
fn the_integral_is_held_while_the_torque_is_beyond_the_effort() {
    let (e, ki, dt) = (0.2, 50.0, 1e-3);
    let r = Reference {
        q: vec![0.0],
        dq: vec![0.0],
        ddq: vec![0.0],
    };
    let mut tau = [0.0];
    let mut torques = |effort: f64| -> Vec<f64> {
        let model = pendulum(effort);
        let mut c = pid(&model, 40.0, ki, 4.0);
        (0..4)
            .map(|k| {
                c.compute(k as f64 * dt, &[e], &[0.0], &r, &mut tau)
                    .unwrap();
                tau[0]
            })
            .collect()
    };
    // |Kp e| = 8 N m against a rated 1 N m: held from the start.
    let saturated = torques(1.0);
    assert!(
        saturated.iter().all(|t| *t == saturated[0]),
        "{saturated:?}"
    );
    assert_eq!(saturated[0], -40.0 * e);
    // Within 100 N m: the first sample has no period behind it, then -Ki e T per sample.
    let free = torques(100.0);
    assert_eq!(free[0], -40.0 * e);
    for k in 1..4 {
        let step = free[k] - free[k - 1];
        assert!((step + ki * e * dt).abs() < 1e-12, "step {k}: {step}");
    }
}

/// `reset` clears the integral and the sample clock: the next torques are a fresh
/// controller's.
#[test]
fn reset_gives_a_fresh_controller() {
    let model = pendulum(100.0);
    let r = Reference::zeros(1);
    let run = |c: &mut LawController<Pid>| -> Vec<f64> {
        let mut tau = [0.0];
        (0..5)
            .map(|k| {
                c.compute(k as f64 * 1e-3, &[0.1], &[0.2], &r, &mut tau)
                    .unwrap();
                tau[0]
            })
            .collect()
    };
    let mut used = pid(&model, 40.0, 40.0, 4.0);
    let first = run(&mut used);
    assert!(used.law().integral()[0] > 0.0);
    used.reset();
    assert_eq!(used.law().integral(), [0.0]);
    assert_eq!(run(&mut used), first);
    assert_eq!(run(&mut pid(&model, 40.0, 40.0, 4.0)), first);
}
