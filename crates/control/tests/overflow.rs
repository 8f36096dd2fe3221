//! A run whose states stay finite but whose metrics overflow f64 (a torque of 1e160 squares to
//! infinity) is reported diverged, naming the figure and the joint, never complete.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use control::{
    AnalyticPlant, ControlError, Controller, Reference, SimulationConfig, TrackingTask, Trajectory,
    simulate,
};

mod support;
use support::pendulum;

/// Holds still, and outputs 1e160 N m at the last control sample only: the state stays finite
/// (no sample checks it after that torque acts), but tau^2 is infinite.
struct LastKick {
    duration: f64,
    s: Vec<f64>,
}

impl Controller for LastKick {
    fn name(&self) -> &str {
        "last_kick"
    }
    fn dof(&self) -> usize {
        1
    }
    fn compute(
        &mut self,
        t: f64,
        _q: &[f64],
        _dq: &[f64],
        _reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        tau[0] = if t >= self.duration - 1.5e-3 {
            1e160
        } else {
            0.0
        };
        Ok(())
    }
    fn sliding(&self) -> &[f64] {
        &self.s
    }
}

#[test]
fn a_run_whose_metrics_overflow_is_diverged_not_complete() {
    let model = pendulum(f64::INFINITY);
    let mut plant = AnalyticPlant::new(model, 1e-4).unwrap();
    let task = TrackingTask {
        trajectory: Trajectory::Constant { q: vec![0.0] },
        perturbation: Default::default(),
        q0: vec![0.0],
        dq0: vec![0.0],
    };
    let config = SimulationConfig {
        duration: 0.01,
        control_period: 1e-3,
        transient_end: 0.005,
        ..SimulationConfig::default()
    };
    let mut controller = LastKick {
        duration: config.duration,
        s: vec![0.0],
    };
    let run = simulate(
        &mut plant,
        &mut controller,
        &task,
        &config,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    assert!(
        run.metrics.rms_tau[0].is_infinite(),
        "the case this test is about: {:?}",
        run.metrics
    );
    let stop = run.stop.as_ref().expect("diverged, not complete");
    let text = stop.to_string();
    assert!(
        text.contains("RMS torque on joint 1 is not finite"),
        "{text}"
    );
    let at = stop.diverged_at().unwrap();
    assert!((at - config.duration).abs() < 1e-12, "at the end: {at}");
}
