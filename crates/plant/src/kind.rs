//! Choosing a plant by name.

use control::scenario::Scenario;
use control::{AnalyticPlant, Model, Plant, PlantError};

/// The plants a study can run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PlantKind {
    /// The analytic model (1) integrated by RK4.
    Analytic,
    /// The rapier3d multibody built from the same URDF.
    Rapier,
}

impl PlantKind {
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Analytic => "analytic",
            PlantKind::Rapier => "rapier",
        }
    }

    /// The scenario's step for this plant, s.
    pub fn step(self, scenario: &Scenario) -> f64 {
        match self {
            PlantKind::Analytic => scenario.plant_step,
            PlantKind::Rapier => scenario.rapier_step,
        }
    }

    /// A plant of the scenario's model, stepping at the scenario's step for this plant or the
    /// control period, whichever is shorter.
    pub fn build_for(
        self,
        scenario: &Scenario,
        control_period: f64,
    ) -> Result<Box<dyn Plant>, PlantError> {
        self.build(&scenario.model, self.step(scenario).min(control_period))
    }

    /// A plant of `model` integrating with steps of at most `step` seconds.
    pub fn build(self, model: &Model, step: f64) -> Result<Box<dyn Plant>, PlantError> {
        match self {
            PlantKind::Analytic => Ok(Box::new(AnalyticPlant::new(model.clone(), step)?)),
            PlantKind::Rapier => Ok(Box::new(crate::RapierPlant::new(model, step)?)),
        }
    }
}

impl std::fmt::Display for PlantKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
