//! `study`: studies of the workspace's controllers, from scenario files.
//!
//! - [`Scenario`]: a TOML file (model, trajectory, perturbation, initial state, sampling, each
//!   plant's `[plant.<name>]` table, controllers with their gains), checked once when read,
//!   with errors that name the file, the key and the value;
//! - [`PlantKind`]: the plant to run on, by name (the analytic RK4 plant or the rapier
//!   multibody);
//! - [`run_controllers`]: the scenario's controllers, each on its own plant and thread;
//! - [`theorem_report`]: Theorem 3.1's figures for the scenario's proposed law;
//! - [`WorkEstimate`]: what a study will cost, checked before it runs;
//! - [`sweep`]: parameter sweeps and Monte Carlo studies over a scenario, on all cores;
//! - [`sampling_study`]: every controller at several control rates;
//! - [`starter_scenario`]: a scenario for any URDF, gains chosen from its model;
//! - [`PAPER_TABLE_I`]: the paper's published Table I.
//!
//! ```no_run
//! use study::{PlantKind, Scenario, run_controllers};
//!
//! let scenario = Scenario::load("assets/scenarios/paper.toml")?;
//! let never = std::sync::atomic::AtomicBool::new(false); // no Ctrl-C handler here
//! let runs = run_controllers(&scenario, &scenario.controllers, PlantKind::Analytic, &scenario.config, &never)?;
//! for run in &runs {
//!     // In SI units inside (rad, or m for a prismatic joint); reports convert.
//!     let deg: Vec<f64> = run.metrics.rmse.iter().map(|e| e.to_degrees()).collect();
//!     println!("{}: RMSE {deg:?} deg", run.controller);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod atomic_file;
pub mod benchmark;
mod error;
mod error_report;
pub mod figure;
#[cfg(feature = "interrupt")]
mod interrupt;
pub mod optimise;
pub mod output_lock;
pub mod palette;
mod paper;
mod plant_kind;
mod run_report;
mod runner;
mod sampling;
pub mod scenario;
mod starter;
pub mod sweep;
mod theorem_report;
pub mod tune;
pub mod units;
mod work;

pub use error::{ScenarioError, StudyError};
pub use error_report::{error_report, exit_code};
#[cfg(feature = "interrupt")]
pub use interrupt::install_interrupt_handler;
pub use paper::PAPER_TABLE_I;
pub use plant_kind::{PlantKind, PlantSettings};
pub use run_report::{ReportedMetrics, RunReport, RunStatus, gains_text};
pub use runner::{controller_labels, run_controllers, unique_labels};
pub use sampling::{RateResult, sampling_study};
pub use scenario::Scenario;
pub use starter::{
    BASELINE_BANDWIDTH, StarterOptions, model_gains, starter_scenario, starter_toml,
    write_starter_scenario,
};
pub use theorem_report::{TheoremReport, model_bounds, theorem_report};
pub use work::{WorkEstimate, joint_step_weight};
