//! Choosing the controllers to run: the scenario's, or laws named on the command line.

use anyhow::{Result, bail};
use control::{LawConfig, Registry};
use study::Scenario;

/// The scenario's controllers for `names`, or every controller of the scenario when `names`
/// is empty. A law of `registry` that the scenario does not configure gets the gains it
/// chooses from the scenario's model ([`study::model_gains`], said on stderr), or its default
/// gains. Gains are checked for the scenario's model.
pub(crate) fn choose_controllers(
    scenario: &Scenario,
    registry: &Registry,
    names: &[String],
) -> Result<Vec<LawConfig>> {
    if names.is_empty() {
        return Ok(scenario.controllers.clone());
    }
    let mut out: Vec<LawConfig> = Vec::new();
    for name in names {
        if out.iter().any(|c| c.name() == name) {
            bail!("--controller {name}: given twice");
        }
        if let Some(c) = scenario.controller(name) {
            out.push(c.clone());
            continue;
        }
        if !registry.contains(name) {
            bail!(
                "--controller {name}: unknown controller; the known ones are {}",
                registry.names().join(", ")
            );
        }
        let n = scenario.model.dof();
        let config = match study::model_gains(scenario, registry, name)? {
            Some((spec, note)) => {
                eprintln!(
                    "{name}: not in the scenario; gains from its model: {}",
                    note.replace('\n', " ")
                );
                spec.check(n)
                    .map_err(|e| anyhow::anyhow!("--controller {name}: {e}"))?
            }
            None => registry
                .default_spec(name)?
                .check(n)
                .map_err(|e| anyhow::anyhow!("--controller {name}: default {e}"))?,
        };
        out.push(config);
    }
    Ok(out)
}
