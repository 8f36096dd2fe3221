//! Running the chosen controllers of a scenario, each on its own plant and thread, keeping
//! what a run recorded even when it stops early (a divergence is worth seeing).

use anyhow::{Result, bail};
use control::scenario::{ControllerSection, KNOWN_LAWS, Scenario};
use control::simulation::Run;
use control::study;
use plant::PlantKind;

/// The scenario's sections for `names`, or every section of the scenario when `names` is
/// empty; a law the scenario does not configure gets its default gains.
pub fn choose_controllers(scenario: &Scenario, names: &[String]) -> Result<Vec<ControllerSection>> {
    if names.is_empty() {
        return Ok(scenario.controllers.clone());
    }
    let mut out: Vec<ControllerSection> = Vec::new();
    for name in names {
        if out.iter().any(|c| c.law() == name) {
            bail!("--controller {name}: given twice");
        }
        let section = match scenario.controller(name) {
            Some(s) => s.clone(),
            None => match ControllerSection::default_for(name) {
                Some(s) => s,
                None => bail!(
                    "--controller {name}: unknown controller; the known ones are {}",
                    KNOWN_LAWS.join(", ")
                ),
            },
        };
        section
            .build(&scenario.model)
            .map_err(|e| anyhow::anyhow!("--controller {name}: {e}"))?;
        out.push(section);
    }
    Ok(out)
}

/// Runs every section on a fresh plant of `kind`, in parallel, keeping partial runs.
pub fn run_all(
    scenario: &Scenario,
    sections: &[ControllerSection],
    kind: PlantKind,
) -> Result<Vec<Run>> {
    let refs: Vec<&ControllerSection> = sections.iter().collect();
    let factory = move |s: &Scenario, period: f64| kind.build_for(s, period);
    study::run_sections_partial(scenario, &refs, &factory, &scenario.config)
        .into_iter()
        .map(|r| r.map_err(anyhow::Error::from))
        .collect()
}
