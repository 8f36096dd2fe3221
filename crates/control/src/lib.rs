//! `control`: sampled tracking control of a robot arm, on any [`Plant`].
//!
//! - the [`Law`] trait (a law is its gains and its torque at a sample; [`LawController`] runs
//!   any law as a [`Controller`]) and the [`Registry`] of laws that files and programs name
//!   ([`LawSpec`], [`LawConfig`]); the built-in laws: the paper's model-free fixed-time law
//!   (6)-(7) with Theorem 3.1 beside it ([`laws::proposed::theorem`]), SFSSMC of the paper's
//!   reference \[3\] as this project reconstructs it, PD + gravity, computed torque,
//!   Slotine-Li's boundary-layer SMC, and independent-joint PID with anti-windup;
//! - references: [`Trajectory`] (with analytic derivatives) and [`Perturbation`];
//! - the [`Plant`] trait and the [`AnalyticPlant`] (the model (1) integrated by RK4);
//! - the sampled simulation loop [`simulate`], with zero-order hold, saturation, measurement
//!   noise and divergence detection, giving a [`Run`]: [`Recording`], typed [`Event`]s and
//!   online [`Metrics`].
//!
//! The paper's model (1) is H(q) ddq + C(q, dq) dq + D dq + g(q) = tau + tau_p. Conventions:
//! f64, SI units, radians (degrees only in the metrics, which are reports).
//!
//! ```
//! use control::{AnalyticPlant, LawSpec, SimulationConfig, TrackingTask, Trajectory, simulate};
//!
//! let model = dynamics::sample::crs_a465()?;
//! // Computed torque holding a set point from a 0.1 rad error on the elbow.
//! let config = LawSpec::default_for("computed_torque").unwrap().check(model.dof())?;
//! let mut controller = config.build(&model)?;
//! let mut plant = AnalyticPlant::new(model.clone(), 1e-4)?;
//! let task = TrackingTask {
//!     trajectory: Trajectory::Constant { q: vec![0.0, 0.3, 0.6] },
//!     perturbation: Default::default(),
//!     q0: vec![0.0, 0.3, 0.7],
//!     dq0: vec![0.0; 3],
//! };
//! let sim = SimulationConfig {
//!     duration: 2.0,
//!     control_period: 1e-3,
//!     transient_end: 1.5,
//!     ..SimulationConfig::default()
//! };
//! // No Ctrl-C handler here: a flag nobody sets.
//! let never = std::sync::atomic::AtomicBool::new(false);
//! let run = simulate(&mut plant, controller.as_mut(), &task, &sim, &never)?.completed()?;
//! assert!(run.metrics.max_abs_e_after[2] < 0.01_f64.to_radians());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Numeric kernels index several parallel per-joint arrays in one loop, and `!(x > 0.0)` is the
// check that also rejects NaN: both are deliberate here.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod analytic_batch;
mod analytic_plant;
mod bias_lanes;
mod controller;
mod event;
mod gain;
mod gain_context;
mod grid_waves;
mod law;
pub mod laws;
mod metrics;
mod nominal;
mod perturbation;
mod plant;
pub mod random;
mod recording;
mod registry;
mod rk4;
mod simulation;
mod trajectory;

pub use analytic_batch::AnalyticBatch;
pub use analytic_plant::{AnalyticPlant, AnalyticSettings};
pub use controller::{ControlError, Controller, check_inputs, check_torque, sig};
pub use dynamics::BATCH_LANES;
pub use event::{Event, EventKind};
pub use gain::{Gain, GainError, Range};
pub use gain_context::{GainContext, ModelGains, ReferenceSample, round_gain, round_gains};
pub use grid_waves::ANCHOR_EVERY;
pub use law::{Law, LawController, Sample, SampleClock};
pub use metrics::{Metrics, MetricsAccumulator};
pub use nominal::Nominal;
pub use perturbation::{Perturbation, PerturbationError, PerturbationSampler, PerturbationTerm};
pub use plant::{MAX_SUBSTEPS, Plant, PlantError, check_state, check_step, substeps};
pub use recording::{Recording, SeriesBand};
pub use registry::{LawConfig, LawSpec, Registry, RegistryError};
pub use simulation::{
    BatchRun, DEFAULT_TAIL_SAMPLES, MAX_CONTROL_SAMPLES, MAX_POSITION, MeasurementNoise, Run,
    SimulationConfig, SimulationError, TrackingTask, simulate, simulate_batch,
};
pub use trajectory::{Reference, Trajectory, TrajectoryBounds, TrajectoryError, TrajectorySampler};

/// The Euclidean norm of a vector.
pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
