//! The paper's study on a scenario: every controller of the scenario on a plant, the metrics,
//! Theorem 3.1's figures, and the sampling-rate study.

use crate::plant::{Plant, PlantError};
use crate::properties::{BoundsSearch, ModelBounds};
use crate::scenario::{ControllerSection, Scenario};
use crate::simulation::{Run, SimulationConfig, SimulationError, SimulationResult, simulate_run};
use crate::theorem::{TheoremFigures, TheoremInputs, theorem_3_1};
use crate::trajectory::Reference;

/// Table I of the paper: position-tracking RMSE per joint, degrees.
pub const PAPER_TABLE_I: [(&str, [f64; 3]); 2] = [
    ("proposed", [0.7582, 0.6337, 0.7118]),
    ("sfssmc", [1.0513, 0.9398, 0.9436]),
];

/// Why a study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("controller `{controller}`: {source}")]
    Simulation {
        controller: String,
        #[source]
        source: SimulationError,
    },
    #[error("cannot build the plant: {0}")]
    Plant(#[from] PlantError),
    #[error("controller `{controller}`: {source}")]
    Controller {
        controller: String,
        #[source]
        source: crate::controller::ControlError,
    },
    #[error("model bounds: {0}")]
    Model(#[from] crate::error::ModelError),
}

/// Builds a fresh plant for a run of the scenario at a control period (s); the factory picks
/// the plant's step (at most the period). Shared by the threads of [`run_all`].
pub type PlantFactory<'a> =
    dyn Fn(&Scenario, f64) -> Result<Box<dyn Plant>, PlantError> + Sync + 'a;

/// Runs one controller of the scenario on a new plant, keeping what it recorded if it stops
/// early (see [`simulate_run`]).
pub fn run_controller_partial(
    scenario: &Scenario,
    section: &ControllerSection,
    make_plant: &PlantFactory<'_>,
    config: &SimulationConfig,
) -> Result<Run, StudyError> {
    let law = section.law().to_string();
    let mut controller =
        section
            .build(&scenario.model)
            .map_err(|source| StudyError::Controller {
                controller: law.clone(),
                source,
            })?;
    let mut plant = make_plant(scenario, config.control_period)?;
    simulate_run(
        plant.as_mut(),
        controller.as_mut(),
        &scenario.trajectory,
        &scenario.perturbation,
        &scenario.q0,
        &scenario.dq0,
        config,
    )
    .map_err(|source| StudyError::Simulation {
        controller: law,
        source,
    })
}

/// Runs one controller of the scenario on a new plant; a run that stops early is an error.
pub fn run_controller(
    scenario: &Scenario,
    section: &ControllerSection,
    make_plant: &PlantFactory<'_>,
    config: &SimulationConfig,
) -> Result<SimulationResult, StudyError> {
    let run = run_controller_partial(scenario, section, make_plant, config)?;
    let controller = run.controller.clone();
    run.into_result()
        .map_err(|source| StudyError::Simulation { controller, source })
}

/// Runs every controller of the scenario, each on its own plant and thread (the runs are
/// independent, and each is deterministic whatever the scheduling). Results in scenario order.
pub fn run_all(
    scenario: &Scenario,
    make_plant: &PlantFactory<'_>,
    config: &SimulationConfig,
) -> Result<Vec<SimulationResult>, StudyError> {
    let sections: Vec<&ControllerSection> = scenario.controllers.iter().collect();
    in_parallel(&sections, |section| {
        run_controller(scenario, section, make_plant, config)
    })
    .into_iter()
    .collect()
}

/// Runs the given sections in parallel, one thread each, keeping partial runs; results in
/// their order.
pub fn run_sections_partial(
    scenario: &Scenario,
    sections: &[&ControllerSection],
    make_plant: &PlantFactory<'_>,
    config: &SimulationConfig,
) -> Vec<Result<Run, StudyError>> {
    in_parallel(sections, |section| {
        run_controller_partial(scenario, section, make_plant, config)
    })
}

/// `f` on every section, one scoped thread each, results in order.
fn in_parallel<T: Send>(
    sections: &[&ControllerSection],
    f: impl Fn(&ControllerSection) -> T + Sync,
) -> Vec<T> {
    std::thread::scope(|scope| {
        let f = &f;
        let handles: Vec<_> = sections
            .iter()
            .map(|section| scope.spawn(move || f(section)))
            .collect();
        handles
            .into_iter()
            .map(|h| match h.join() {
                Ok(result) => result,
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    })
}

/// The model bounds and Theorem 3.1's figures for the scenario's proposed law (if it has one).
#[derive(Clone, Debug, serde::Serialize)]
pub struct TheoremReport {
    pub inputs: TheoremInputs,
    pub figures: TheoremFigures,
}

/// Theorem 3.1 for the scenario's proposed law, or `None` without one.
pub fn theorem_report(scenario: &Scenario, bounds: &ModelBounds) -> Option<TheoremReport> {
    let n = scenario.model.dof();
    let gains = scenario.controller("proposed")?.proposed_gains(n)?;
    let t0 = scenario.config.t0;
    let tb = scenario
        .trajectory
        .bounds(t0, t0 + scenario.config.duration, 1e-3);
    let mut r0 = Reference::zeros(n);
    scenario.trajectory.sample(t0, &mut r0);
    let e0: Vec<f64> = (0..n).map(|i| scenario.q0[i] - r0.q[i]).collect();
    let s0: Vec<f64> = (0..n)
        .map(|i| scenario.dq0[i] - r0.dq[i] + gains.lambda[i] * e0[i])
        .collect();
    let inputs = TheoremInputs {
        bounds: bounds.clone(),
        d_max: scenario
            .model
            .joints
            .iter()
            .map(|j| j.damping)
            .fold(0.0, f64::max),
        v_max: tb.v_max,
        a_max: tb.a_max,
        s0,
        e0,
        p_max: scenario.perturbation.bound(),
    };
    let figures = theorem_3_1(&gains, &inputs);
    Some(TheoremReport { inputs, figures })
}

/// The model bounds of the scenario's model, with the default search.
pub fn model_bounds(scenario: &Scenario) -> Result<ModelBounds, StudyError> {
    Ok(scenario.model.bounds(&BoundsSearch::default())?)
}

/// One cell of the sampling-rate study.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RateResult {
    pub controller: String,
    pub control_rate_hz: f64,
    pub stable: bool,
    /// When the run diverged, s.
    pub diverged_at_s: Option<f64>,
    /// RMSE per joint, degrees, for a completed run.
    pub rmse_deg: Option<Vec<f64>>,
    /// max |e| after the transient, degrees, for a completed run.
    pub max_abs_e_after_deg: Option<Vec<f64>>,
    pub wall_s: f64,
}

/// Every controller of the scenario at each control rate (Hz); the plant step stays the
/// scenario's (or the control period, if shorter).
pub fn sampling_study(
    scenario: &Scenario,
    rates_hz: &[f64],
    make_plant: &PlantFactory<'_>,
) -> Result<Vec<RateResult>, StudyError> {
    let mut out = Vec::new();
    for section in &scenario.controllers {
        for &rate in rates_hz {
            let mut config = scenario.config.clone();
            config.control_period = 1.0 / rate;
            config.record_every = usize::MAX / 2;
            let start = std::time::Instant::now();
            let result = run_controller(scenario, section, make_plant, &config);
            let wall_s = start.elapsed().as_secs_f64();
            out.push(match result {
                Ok(r) => RateResult {
                    controller: section.law().into(),
                    control_rate_hz: rate,
                    stable: true,
                    diverged_at_s: None,
                    rmse_deg: Some(r.metrics.rmse_deg),
                    max_abs_e_after_deg: Some(r.metrics.max_abs_e_after_deg),
                    wall_s,
                },
                Err(StudyError::Simulation { source, .. }) if source.diverged_at().is_some() => {
                    RateResult {
                        controller: section.law().into(),
                        control_rate_hz: rate,
                        stable: false,
                        diverged_at_s: source.diverged_at(),
                        rmse_deg: None,
                        max_abs_e_after_deg: None,
                        wall_s,
                    }
                }
                Err(e) => return Err(e),
            });
        }
    }
    Ok(out)
}
