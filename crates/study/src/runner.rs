//! The study runner: controllers of a scenario, each on its own plant and thread.

use std::sync::atomic::AtomicBool;

use control::{LawConfig, Run, SimulationConfig, simulate};

use crate::error::StudyError;
use crate::plant_kind::PlantKind;
use crate::scenario::Scenario;

/// The label of each controller of a list: its law's name, and for a second, third, ...
/// controller of the same law `<name>_2`, `<name>_3`, ..., so that runs, files and plots of two
/// gain sets of one law never merge.
pub fn controller_labels(controllers: &[LawConfig]) -> Vec<String> {
    unique_labels(controllers.iter().map(|c| c.name()))
}

/// [`controller_labels`] of any names (a controller outside the registry has one too): each
/// name as it is the first time, `<name>_2`, `<name>_3`, ... after.
pub fn unique_labels<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut seen: Vec<&str> = Vec::new();
    names
        .into_iter()
        .map(|name| {
            let count = seen.iter().filter(|&&n| n == name).count();
            seen.push(name);
            if count == 0 {
                name.to_string()
            } else {
                format!("{name}_{}", count + 1)
            }
        })
        .collect()
}

/// Runs each of `controllers` on a new plant of `plant`, with `config`, one thread each (the
/// runs are independent, and each is deterministic whatever the scheduling). Results in the
/// order given, each run named by [`controller_labels`]; a run that stops early is a [`Run`] with its [`Run::stop`], holding what it
/// recorded up to the stop. Errors are only for runs that cannot start (a plant or controller
/// that cannot be built, bad settings).
///
/// Each run stops at its next control sample once `interrupt` is set (a Ctrl-C handler sets
/// it; pass `&AtomicBool::new(false)` for none): those runs end with
/// [`control::SimulationError::Interrupted`] and keep what they recorded.
pub fn run_controllers(
    scenario: &Scenario,
    controllers: &[LawConfig],
    plant: PlantKind,
    config: &SimulationConfig,
    interrupt: &AtomicBool,
) -> Result<Vec<Run>, StudyError> {
    let labels = controller_labels(controllers);
    std::thread::scope(|scope| {
        let handles: Vec<_> = controllers
            .iter()
            .map(|law| scope.spawn(move || run_one(scenario, law, plant, config, interrupt)))
            .collect();
        handles
            .into_iter()
            .zip(labels)
            .map(|(h, label)| match h.join() {
                Ok(result) => result.map(|mut run| {
                    run.controller = label;
                    run
                }),
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    })
}

fn run_one(
    scenario: &Scenario,
    law: &LawConfig,
    kind: PlantKind,
    config: &SimulationConfig,
    interrupt: &AtomicBool,
) -> Result<Run, StudyError> {
    let mut controller = law
        .build(&scenario.model)
        .map_err(|source| StudyError::Controller {
            controller: law.name(),
            source,
        })?;
    let mut plant = kind
        .build(&scenario.model, &scenario.plants, config.control_period)
        .map_err(|source| StudyError::Plant {
            plant: kind.name(),
            source,
        })?;
    simulate(
        plant.as_mut(),
        controller.as_mut(),
        &scenario.task,
        config,
        interrupt,
    )
    .map_err(|source| StudyError::Simulation {
        controller: law.name().to_string(),
        source,
    })
}
