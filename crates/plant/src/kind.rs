//! Choosing a plant by name.

use control::{AnalyticPlant, Model, Plant, PlantError};

/// The plants a study can run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PlantKind {
    /// The analytic model (1) integrated by RK4.
    Analytic,
}

impl PlantKind {
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Analytic => "analytic",
        }
    }

    /// A plant of `model` integrating with steps of at most `step` seconds.
    pub fn build(self, model: &Model, step: f64) -> Result<Box<dyn Plant>, PlantError> {
        match self {
            PlantKind::Analytic => Ok(Box::new(AnalyticPlant::new(model.clone(), step)?)),
        }
    }
}
