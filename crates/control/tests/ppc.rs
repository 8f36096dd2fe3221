//! Prescribed-performance control against its guarantee: on a pendulum tracking a sinusoid
//! under a sinusoidal perturbation the error never leaves the prescribed funnel, computed
//! here from its definition, and ends inside rho_inf; a loop too weak to hold the funnel stops
//! with an error that names the joint, not a NaN.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod support;

use control::laws::ppc::{Ppc, PpcSpec};
use control::{
    AnalyticPlant, ControlError, SimulationConfig, SimulationError, TrackingTask, Trajectory,
    simulate,
};
use support::{controller, pendulum, run, sinusoid};

fn spec(k2: f64) -> PpcSpec {
    PpcSpec {
        rho0: 0.3.into(),
        rho_inf: 0.005.into(),
        rho2_0: 5.0.into(),
        rho2_inf: 1.0.into(),
        l: 3.0.into(),
        k1: 2.0.into(),
        k2: k2.into(),
    }
}

fn wave() -> Trajectory {
    Trajectory::SumOfSines {
        offset: vec![0.3],
        omega: vec![2.0],
        amplitude: vec![vec![0.4]],
        phase: vec![vec![0.0]],
    }
}

#[test]
fn the_error_never_leaves_its_funnel() {
    let model = pendulum(100.0);
    let mut c = controller::<Ppc>(&spec(2.0), &model);
    // q_d(0) = 0.3; start 0.1 rad off, inside rho1_0 = 0.3.
    let rec = run(
        &model,
        &mut c,
        wave(),
        sinusoid(1, 0.5, 3.0),
        vec![0.4],
        vec![0.8],
        6.0,
        1e-4,
    );
    let mut worst: f64 = 0.0;
    for (t, e) in rec.t.iter().zip(&rec.e) {
        let rho = (0.3 - 0.005) * (-3.0 * t).exp() + 0.005;
        worst = worst.max(e.abs() / rho);
    }
    assert!(worst < 1.0, "|e| / rho1 reached {worst}");
    let last = rec.e[rec.e.len() - 1].abs();
    assert!(last < 0.005, "final |e| {last} rad");
}

#[test]
fn a_loop_too_weak_for_its_funnel_stops_with_the_joint_named() {
    let model = pendulum(100.0);
    let mut c = controller::<Ppc>(&spec(0.05), &model);
    let mut plant = AnalyticPlant::new(model.clone(), 1e-5).unwrap();
    let task = TrackingTask {
        trajectory: wave(),
        perturbation: Default::default(),
        q0: vec![0.4],
        dq0: vec![0.8],
    };
    let config = SimulationConfig {
        duration: 6.0,
        control_period: 1e-4,
        ..SimulationConfig::default()
    };
    let run = simulate(
        &mut plant,
        &mut c,
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    match run.stop {
        Some(SimulationError::Control(ControlError::Funnel {
            joint: 0, t, xi, ..
        })) => {
            assert!(t > 0.0 && xi.abs() >= 1.0, "t {t}, xi {xi}");
        }
        other => panic!("expected the funnel to be left: {other:?}"),
    }
}
