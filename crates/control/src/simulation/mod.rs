//! The run engine: a sampled controller on a plant, with the torque held between samples.
//! - `config`: what a run tracks and how it runs ([`TrackingTask`], [`SimulationConfig`]);
//! - `run`: a run alone, start to end ([`simulate`] -> [`Run`], or [`SimulationError`]);
//! - `state`: one run's state between samples, shared by a run alone and a batch's lane;
//! - `batch`: up to eight runs in lock step on a batched plant ([`simulate_batch`]).

mod batch;
mod config;
mod run;
mod state;

pub use batch::{BatchRun, simulate_batch};
pub use config::{
    DEFAULT_TAIL_SAMPLES, MAX_CONTROL_SAMPLES, MAX_POSITION, MeasurementNoise, SimulationConfig,
    TrackingTask,
};
pub use run::{Run, SimulationError, simulate};
