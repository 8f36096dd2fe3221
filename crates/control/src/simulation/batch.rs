//! The simulation loop over a batch: up to [`BATCH_LANES`] runs on the lanes of an
//! [`AnalyticBatch`], in lock step.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use dynamics::BATCH_LANES;

use super::config::{SimulationConfig, TrackingTask};
use super::run::{Run, SimulationError};
use super::state::RunState;
use crate::analytic_batch::AnalyticBatch;
use crate::bias_lanes::BiasLanes;
use crate::controller::Controller;
use crate::plant::PlantError;

/// One run of a batch: its controller, what it tracks and how it runs.
pub struct BatchRun<'a> {
    /// The controller, reset at the start.
    pub controller: &'a mut dyn Controller,
    /// The reference, perturbation and initial state.
    pub task: &'a TrackingTask,
    /// The run's settings; every run of a batch has the same control period.
    pub config: &'a SimulationConfig,
}

/// Runs each of `runs` on its lane of `plant`, in lock step: at every control sample each
/// running lane computes its torque exactly as [`crate::simulate`] does (the same code; the
/// nominal C(q, dq) dq + g(q) of a law that names its model, [`Controller::nominal`], computed
/// for all such lanes at once, to the bits each law computes alone), then the batch integrates every lane's period at once. Each run's result is the one
/// [`crate::simulate`] gives for it on a [`crate::AnalyticPlant`] of its lane's
/// model and the batch's step, to the last bit (a run that stops early stops alone, the others go on),
/// except [`Run::wall_s`], which is the batch's wall time shared equally between its runs.
///
/// Runs of different durations end at their own sample. A call whose runs do not fit the batch
/// (more runs than lanes, different control periods) is the `Err`; a run that cannot start is
/// its own `Err` in the list.
pub fn simulate_batch<'a>(
    plant: &mut AnalyticBatch,
    runs: &mut [BatchRun<'a>],
    interrupt: &AtomicBool,
) -> Result<Vec<Result<Run, SimulationError>>, SimulationError> {
    let started = Instant::now();
    if runs.len() > plant.lanes() {
        return Err(SimulationError::Config {
            field: "runs",
            value: runs.len().to_string(),
            expected: "at most the batch's lanes",
        });
    }
    let Some(period) = runs.first().map(|r| r.config.control_period) else {
        return Ok(Vec::new());
    };
    if let Some(r) = runs
        .iter()
        .find(|r| r.config.control_period.to_bits() != period.to_bits())
    {
        return Err(SimulationError::Config {
            field: "control_period",
            value: r.config.control_period.to_string(),
            expected: "the same control period in every run of a batch",
        });
    }
    let n = plant.dof();
    let mut results: Vec<Option<Result<Run, SimulationError>>> = Vec::with_capacity(runs.len());
    let mut states: Vec<Option<RunState<'a>>> = Vec::with_capacity(runs.len());
    for (lane, run) in runs.iter_mut().enumerate() {
        let (task, config): (&'a TrackingTask, &'a SimulationConfig) = (run.task, run.config);
        let state = RunState::new(n, run.controller, task, config).and_then(|state| {
            plant.set_state(lane, config.t0, &task.q0, &task.dq0)?;
            Ok(state)
        });
        match state {
            Ok(state) => {
                states.push(Some(state));
                results.push(None);
            }
            Err(e) => {
                states.push(None);
                results.push(Some(Err(e)));
            }
        }
    }
    let steps = states.iter().flatten().map(|s| s.steps).max().unwrap_or(0);
    // Runs of one trajectory sampled at the same times (most batches of a sweep): the first of
    // them samples the reference, the others copy it (the same computation, done once).
    let leader: Vec<Option<usize>> = (0..states.len())
        .map(|lane| {
            let me = states[lane].as_ref()?;
            (0..lane).find(|&j| {
                states[j]
                    .as_ref()
                    .is_some_and(|o| o.same_reference_times(me))
            })
        })
        .collect();
    let mut failed: [Option<PlantError>; BATCH_LANES] = Default::default();
    let mut end = |lane: usize,
                   stopped: Option<SimulationError>,
                   states: &mut Vec<Option<RunState<'a>>>,
                   runs: &mut [BatchRun<'a>],
                   plant: &mut AnalyticBatch| {
        if let Some(state) = states[lane].take() {
            plant.stop(lane);
            let run = state.finish(
                stopped,
                &*runs[lane].controller,
                "analytic",
                plant.time(lane),
                plant.q(lane),
                plant.dq(lane),
            );
            results[lane] = Some(Ok(run));
        }
    };
    // The nominal terms of the model-based laws' runs (SFSSMC), computed for them all at once.
    let mut bias = {
        let controllers: Vec<&dyn Controller> = runs.iter().map(|r| &*r.controller).collect();
        BiasLanes::new(&controllers, n, plant.lanes())
    };
    let mut stopped: [Option<SimulationError>; BATCH_LANES] = Default::default();
    let mut shares: [Option<usize>; BATCH_LANES] = [None; BATCH_LANES];
    for k in 0..steps {
        // Each running lane's checks and measurement, then the nominal terms of those served,
        // then the references, the laws computed over lanes, and each lane's torque: the steps
        // of a run alone (`RunState::measure`, `RunState::sample_reference`, `RunState::act`),
        // lane by lane.
        for lane in 0..states.len() {
            let Some(state) = states[lane].as_mut() else {
                continue;
            };
            if k >= state.steps {
                end(lane, None, &mut states, runs, plant);
                continue;
            }
            if let Err(e) = state.measure(k, plant.q(lane), plant.dq(lane), interrupt) {
                end(lane, Some(e), &mut states, runs, plant);
                continue;
            }
            if let Some(bias) = bias.as_mut().filter(|b| b.serves(lane)) {
                let (q, dq) = state.measured(plant.q(lane), plant.dq(lane));
                bias.set_state(lane, q, dq);
            }
        }
        if let Some(bias) = bias.as_mut() {
            bias.compute();
        }
        // A lane whose leader (an earlier lane) runs reads the leader's reference; the others
        // sample their own. (A lane that fails below ends after this sample's loop, so that a
        // reference read stays in place; its plant is not touched before then.)
        for lane in 0..states.len() {
            shares[lane] = leader[lane].filter(|&j| states[j].is_some());
            if let Some(state) = states[lane].as_mut().filter(|_| shares[lane].is_none()) {
                state.sample_reference(k);
            }
        }
        for lane in 0..states.len() {
            let (earlier, rest) = states.split_at_mut(lane);
            let Some(state) = rest[0].as_mut() else {
                continue;
            };
            let shared = shares[lane]
                .and_then(|j| earlier[j].as_ref())
                .map(RunState::reference);
            let controller = &mut *runs[lane].controller;
            let terms = bias
                .as_ref()
                .filter(|b| b.serves(lane))
                .map(|b| b.terms(lane));
            let sampled = state
                .act(k, controller, plant.q(lane), plant.dq(lane), shared, terms)
                .and_then(|()| Ok(plant.set_torque(lane, &state.tau, &state.tau_p)?));
            if let Err(e) = sampled {
                stopped[lane] = Some(e);
            }
        }
        for lane in 0..states.len() {
            if let Some(e) = stopped[lane].take() {
                end(lane, Some(e), &mut states, runs, plant);
            }
        }
        if states.iter().all(Option::is_none) {
            break;
        }
        plant.step(period, &mut failed);
        for lane in 0..states.len() {
            if let Some(e) = failed[lane].take() {
                end(lane, Some(e.into()), &mut states, runs, plant);
            }
        }
    }
    for lane in 0..states.len() {
        end(lane, None, &mut states, runs, plant);
    }
    let share = started.elapsed().as_secs_f64() / runs.len() as f64;
    Ok(results
        .into_iter()
        .map(|r| {
            let mut r = r.unwrap_or(Err(SimulationError::Config {
                field: "runs",
                value: "a lane".to_string(),
                expected: "a result for every run",
            }));
            if let Ok(run) = &mut r {
                run.wall_s = share;
            }
            r
        })
        .collect())
}
