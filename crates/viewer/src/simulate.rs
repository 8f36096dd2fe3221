//! Choosing the controllers to run: the scenario's, or laws named on the command line.

use anyhow::{Result, bail};
use control::{LAW_NAMES, LawConfig, LawSpec};
use study::Scenario;

/// The scenario's controllers for `names`, or every controller of the scenario when `names`
/// is empty; a law the scenario does not configure gets its default gains, checked for the
/// scenario's model.
pub(crate) fn choose_controllers(scenario: &Scenario, names: &[String]) -> Result<Vec<LawConfig>> {
    if names.is_empty() {
        return Ok(scenario.controllers.clone());
    }
    let mut out: Vec<LawConfig> = Vec::new();
    for name in names {
        if out.iter().any(|c| c.name() == name) {
            bail!("--controller {name}: given twice");
        }
        let config = match scenario.controller(name) {
            Some(c) => c.clone(),
            None => match LawSpec::default_for(name) {
                Some(spec) => spec
                    .check(scenario.model.dof())
                    .map_err(|e| anyhow::anyhow!("--controller {name}: default {e}"))?,
                None => bail!(
                    "--controller {name}: unknown controller; the known ones are {}",
                    LAW_NAMES.join(", ")
                ),
            },
        };
        out.push(config);
    }
    Ok(out)
}
