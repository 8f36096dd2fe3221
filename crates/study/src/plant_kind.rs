//! Choosing a plant by name, with each plant's settings from the scenario.

use control::{AnalyticPlant, AnalyticSettings, Plant, PlantError};
use dynamics::Model;
use plant::{RapierPlant, RapierSettings};

/// Every plant's settings, from the scenario's `[plant.<name>]` tables (defaults otherwise).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantSettings {
    /// `[plant.analytic]`.
    pub analytic: AnalyticSettings,
    /// `[plant.rapier]`.
    pub rapier: RapierSettings,
}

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
    /// Every plant, in the order lists name them.
    pub const ALL: [PlantKind; 2] = [PlantKind::Analytic, PlantKind::Rapier];

    /// The plant's name, as in `[plant.<name>]` and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Analytic => "analytic",
            PlantKind::Rapier => "rapier",
        }
    }

    /// The plant named `name` ([`PlantKind::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Every plant's name, quoted and comma-separated, for errors.
    pub fn names() -> String {
        Self::ALL
            .iter()
            .map(|p| format!("\"{}\"", p.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// This plant's largest step in `settings`, s.
    pub fn step(self, settings: &PlantSettings) -> f64 {
        match self {
            PlantKind::Analytic => settings.analytic.step,
            PlantKind::Rapier => settings.rapier.step,
        }
    }

    /// Sets this plant's largest step in `settings`, s.
    pub fn set_step(self, settings: &mut PlantSettings, step: f64) {
        match self {
            PlantKind::Analytic => settings.analytic.step = step,
            PlantKind::Rapier => settings.rapier.step = step,
        }
    }

    /// A plant of `model` at rest, stepping at its step in `settings` or the control period,
    /// whichever is shorter.
    pub fn build(
        self,
        model: &Model,
        settings: &PlantSettings,
        control_period: f64,
    ) -> Result<Box<dyn Plant>, PlantError> {
        let step = self.step(settings).min(control_period);
        match self {
            PlantKind::Analytic => Ok(Box::new(AnalyticPlant::new(model.clone(), step)?)),
            PlantKind::Rapier => Ok(Box::new(RapierPlant::new(model, step)?)),
        }
    }
}

impl std::fmt::Display for PlantKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
