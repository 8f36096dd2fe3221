//! Theorem 3.1's figures for a scenario's proposed law, from the model bounds, the trajectory's
//! bounds, the initial error and the perturbation bound.

use std::sync::atomic::AtomicBool;

use control::Reference;
use control::laws::proposed::theorem::{TheoremFigures, TheoremInputs, theorem_3_1};
use dynamics::{BoundsSearch, ModelBounds};

use crate::error::StudyError;
use crate::scenario::Scenario;

/// The inputs and figures of Theorem 3.1 for the scenario's proposed law.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TheoremReport {
    /// What the theorem needs besides the gains.
    pub inputs: TheoremInputs,
    /// Its figures: (12), (13), (18)-(23), (35), (41).
    pub figures: TheoremFigures,
}

/// Theorem 3.1 for the scenario's proposed law, or `None` without one.
pub fn theorem_report(scenario: &Scenario, bounds: &ModelBounds) -> Option<TheoremReport> {
    let n = scenario.model.dof();
    let gains = scenario
        .controller("proposed")?
        .gains::<control::laws::proposed::Proposed>()?;
    let task = &scenario.task;
    let t0 = scenario.config.t0;
    let tb = task
        .trajectory
        .bounds(t0, t0 + scenario.config.duration, 1e-3);
    let mut r0 = Reference::zeros(n);
    task.trajectory.sample(t0, &mut r0);
    let lambda = gains.lambda();
    let e0: Vec<f64> = (0..n).map(|i| task.q0[i] - r0.q[i]).collect();
    let s0: Vec<f64> = (0..n)
        .map(|i| task.dq0[i] - r0.dq[i] + lambda[i] * e0[i])
        .collect();
    let inputs = TheoremInputs {
        bounds: bounds.clone(),
        d_max: scenario.model.damping().into_iter().fold(0.0, f64::max),
        v_max: tb.v_max,
        a_max: tb.a_max,
        s0,
        e0,
        p_max: task.perturbation.bound(),
    };
    let figures = theorem_3_1(gains, &inputs);
    Some(TheoremReport { inputs, figures })
}

/// The model bounds of the scenario's model, with the default search; `None` when `interrupt`
/// is set before the search ends.
pub fn model_bounds(
    scenario: &Scenario,
    interrupt: &AtomicBool,
) -> Result<Option<ModelBounds>, StudyError> {
    Ok(scenario.model.bounds(&BoundsSearch::default(), interrupt)?)
}
