//! A run start to end ([`simulate`]) and what it gives ([`Run`], [`SimulationError`]).

use std::sync::atomic::AtomicBool;

use super::config::{SimulationConfig, TrackingTask};
use super::state::RunState;
use crate::controller::{ControlError, Controller};
use crate::event::Event;
use crate::metrics::Metrics;
use crate::plant::{Plant, PlantError};
use crate::recording::Recording;

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimulationError {
    /// A joint speed beyond the bound, or a non-finite position.
    #[error("the run diverged at t = {t:.6} s: {reason} (q = {q:?} rad, dq = {dq:?} rad/s)")]
    Diverged {
        /// Simulated time, s.
        t: f64,
        /// What happened.
        reason: String,
        /// Joint positions at the time, rad.
        q: Vec<f64>,
        /// Joint velocities at the time, rad/s.
        dq: Vec<f64>,
    },
    /// The caller asked the run to stop (for example on Ctrl-C), at this sample.
    #[error("the run was interrupted at t = {t:.6} s")]
    Interrupted {
        /// Simulated time, s.
        t: f64,
    },
    /// A setting out of range.
    #[error("bad simulation setting {field} = {value}: expected {expected}")]
    Config {
        /// The setting.
        field: &'static str,
        /// The offending value.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// Controller, plant and task of different joint counts.
    #[error(
        "the controller has {controller} joints, the plant {plant}, the trajectory {trajectory}, the initial state {initial}"
    )]
    Dimension {
        /// The controller's joint count.
        controller: usize,
        /// The plant's joint count.
        plant: usize,
        /// The trajectory's joint count.
        trajectory: usize,
        /// The initial state's length.
        initial: usize,
    },
    /// The controller failed.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] PlantError),
}

/// The index of the entry of largest magnitude (a non-finite one first).
fn worst_entry(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite()).or_else(|| {
        values
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map(|(i, _)| i)
    })
}

impl SimulationError {
    /// The joint that went first, for a run that diverged: the one with a non-finite position
    /// or velocity, else the fastest (for an overflowing controller, the one whose sliding
    /// variable is largest).
    pub fn joint(&self) -> Option<usize> {
        match self {
            SimulationError::Diverged { q, dq, .. }
            | SimulationError::Plant(PlantError::NonFinite { q, dq, .. }) => q
                .iter()
                .position(|v| !v.is_finite())
                .or_else(|| worst_entry(dq)),
            SimulationError::Control(ControlError::Overflow { s, .. }) => worst_entry(s),
            SimulationError::Control(ControlError::Funnel { joint, .. }) => Some(*joint),
            _ => None,
        }
    }

    /// The time of divergence, if the run diverged.
    pub fn diverged_at(&self) -> Option<f64> {
        match self {
            SimulationError::Diverged { t, .. } => Some(*t),
            SimulationError::Plant(PlantError::NonFinite { t, .. }) => Some(*t),
            SimulationError::Control(
                ControlError::Overflow { t, .. } | ControlError::Funnel { t, .. },
            ) => Some(*t),
            _ => None,
        }
    }
}

/// One run of a controller on a plant: what was recorded, what happened, the metrics over the
/// samples run, and why it stopped early, if it did.
#[derive(Debug)]
pub struct Run {
    /// The controller's name.
    pub controller: String,
    /// What the controller's sliding variable is called ("s" or "sigma").
    pub sliding_symbol: &'static str,
    /// The plant's name.
    pub plant: String,
    /// The recorded time series, up to the stop.
    pub recording: Recording,
    /// What happened, in time order.
    pub events: Vec<Event>,
    /// The metrics over every control sample run (all of them for a complete run).
    pub metrics: Metrics,
    /// Why the run stopped before its end (a divergence, an overflow, a plant failure), or
    /// `None` for a complete run.
    pub stop: Option<SimulationError>,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
}

impl Run {
    /// Whether the run went to its end.
    pub fn is_complete(&self) -> bool {
        self.stop.is_none()
    }

    /// The run if it went to its end, or why it stopped.
    pub fn completed(self) -> Result<Run, SimulationError> {
        match self.stop {
            None => Ok(self),
            Some(e) => Err(e),
        }
    }
}

/// Runs `controller` on `plant` from the task's initial state at `config.t0`, tracking its
/// trajectory under its perturbation, keeping what was recorded when the run stops early.
///
/// Each control period: sample the reference at t_k, measure (with optional noise), compute
/// tau_k, saturate (optional), and let the plant integrate over the period with tau_k and
/// tau_p(t_k) held. The metrics are taken at every sample; the recording at every
/// `record_every`-th. A non-finite state, a speed beyond `max_speed`, a position beyond
/// [`MAX_POSITION`](super::MAX_POSITION), or a non-finite torque ends
/// the run with an error that says when and in what state.
/// Bad settings, mismatched dimensions or a bad initial state are errors before the run
/// starts; a stop during the run is [`Run::stop`].
///
/// The run stops at the next control sample once `interrupt` is set (from a signal handler or
/// another thread; pass `&AtomicBool::new(false)` for none): it ends with
/// [`SimulationError::Interrupted`] as its [`Run::stop`], and keeps what it recorded.
pub fn simulate(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    task: &TrackingTask,
    config: &SimulationConfig,
    interrupt: &AtomicBool,
) -> Result<Run, SimulationError> {
    let mut run = RunState::new(plant.dof(), controller, task, config)?;
    plant.set_state(config.t0, &task.q0, &task.dq0)?;
    // A law on the plant's own model, measuring the state itself, takes its C dq + g from the
    // terms the plant's next step computes anyway (the same bits: see `Plant::prepare_bias`).
    let share_bias = config.measurement_noise.is_none()
        && controller
            .nominal()
            .is_some_and(|nominal| plant.shares_bias_with(nominal));
    let mut bias = vec![0.0; plant.dof()];
    let mut run_loop = || -> Result<(), SimulationError> {
        for k in 0..run.steps {
            run.measure(k, plant.q(), plant.dq(), interrupt)?;
            let given = (share_bias && plant.prepare_bias(&mut bias)).then_some(&bias[..]);
            run.sample_reference(k);
            run.act(k, controller, plant.q(), plant.dq(), None, given)?;
            plant.step(&run.tau, &run.tau_p, config.control_period)?;
        }
        Ok(())
    };
    let stopped = run_loop().err();
    Ok(run.finish(
        stopped,
        controller,
        plant.name(),
        plant.time(),
        plant.q(),
        plant.dq(),
    ))
}
