//! The sampling-rate study: every controller of a scenario at each of several control rates.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::StudyError;
use crate::plant_kind::PlantKind;
use crate::run_report::ReportedMetrics;
use crate::runner::run_controllers;
use crate::scenario::Scenario;
use crate::units::joint_kinds;

/// One cell of the sampling-rate study.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RateResult {
    /// The controller's name.
    pub controller: String,
    /// The control rate, Hz.
    pub control_rate_hz: f64,
    /// Whether the run went to its end.
    pub stable: bool,
    /// When the run diverged, s.
    pub diverged_at_s: Option<f64>,
    /// The metrics of a completed run, each joint in its report unit.
    pub metrics: Option<ReportedMetrics>,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
}

/// Every controller of the scenario at each control rate (Hz); each plant's step stays the
/// scenario's (or the control period, if shorter). Nothing is recorded. The controllers of one
/// rate run in parallel, one thread each; the cells come controller by controller, each
/// controller's rates in the order given. `None` when `interrupt` is set before the study ends
/// (a part of the table would answer no question).
pub fn sampling_study(
    scenario: &Scenario,
    rates_hz: &[f64],
    plant: PlantKind,
    interrupt: &AtomicBool,
) -> Result<Option<Vec<RateResult>>, StudyError> {
    let kinds = joint_kinds(&scenario.model);
    let laws = &scenario.controllers;
    let mut by_law: Vec<Vec<RateResult>> = laws.iter().map(|_| Vec::new()).collect();
    for &rate in rates_hz {
        let mut config = scenario.config.clone();
        config.control_period = 1.0 / rate;
        config.record_metrics_only();
        let runs = run_controllers(scenario, laws, plant, &config, interrupt)?;
        if interrupt.load(Ordering::SeqCst) {
            return Ok(None);
        }
        for (cells, run) in by_law.iter_mut().zip(runs) {
            let complete = run.is_complete();
            cells.push(RateResult {
                controller: run.controller.clone(),
                control_rate_hz: rate,
                stable: complete,
                diverged_at_s: run.stop.as_ref().and_then(|s| s.diverged_at()),
                metrics: complete.then(|| ReportedMetrics::of(&run.metrics, &kinds)),
                wall_s: run.wall_s,
            });
        }
    }
    Ok(Some(by_law.into_iter().flatten().collect()))
}
