//! The scenario file's tables, as serde reads them. Unknown keys are errors; values are
//! checked afterwards, in [`super::Scenario::from_toml`].

use std::path::PathBuf;

use control::{AnalyticSettings, Gain, PerturbationTerm, Trajectory};
use plant::RapierSettings;
use serde::Deserialize;

/// The whole file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) description: String,
    pub(crate) model: ModelSection,
    pub(crate) trajectory: Trajectory,
    #[serde(default)]
    pub(crate) perturbation: Vec<PerturbationTerm>,
    pub(crate) initial_state: InitialStateSection,
    pub(crate) simulation: SimulationSection,
    #[serde(default)]
    pub(crate) plant: PlantSection,
    /// Each `[[controllers]]` table: `law` and the law's gains, read through the registry.
    pub(crate) controllers: Vec<toml::Table>,
}

/// `[model]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelSection {
    /// The URDF, relative to the scenario file.
    pub(crate) urdf: PathBuf,
    /// Overrides the URDF's joint damping, N m s/rad.
    pub(crate) damping: Option<Gain>,
    /// Rotor inertia per joint, kg m^2.
    pub(crate) armature: Option<Gain>,
    /// Joints turned into fixed joints at the given positions (rad or m), by name.
    #[serde(default)]
    pub(crate) lock: std::collections::BTreeMap<String, f64>,
    /// Where `package://NAME` meshes are: NAME = folder, relative to the scenario file.
    #[serde(default)]
    pub(crate) package_paths: std::collections::BTreeMap<String, PathBuf>,
    /// Load a moving link whose inertia no rigid body has (triangle inequality) with every
    /// principal moment set to their mean, with a warning ([`dynamics::UrdfOptions`]).
    #[serde(default)]
    pub(crate) balance_inertia: bool,
    /// Moving links without an `<inertial>` get the body of their geometry
    /// ([`dynamics::InertiaFromGeometry`]): `{ density = kg/m^3 }` or `{ mass = kg }`.
    pub(crate) inertia_from_geometry: Option<GeometryInertiaSection>,
}

/// `[model] inertia_from_geometry`: exactly one of a density and a total mass.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GeometryInertiaSection {
    /// kg/m^3.
    pub(crate) density: Option<f64>,
    /// kg, spread over the estimated links by volume.
    pub(crate) mass: Option<f64>,
}

/// `[initial_state]`: q(t0) = q_d(t0) + q_offset_deg (degrees) and dq(t0) = dq_d(t0) +
/// dq_offset, or absolute `q`, `dq`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialStateSection {
    pub(crate) q_offset_deg: Option<Gain>,
    pub(crate) dq_offset: Option<Gain>,
    pub(crate) q: Option<Vec<f64>>,
    pub(crate) dq: Option<Vec<f64>>,
}

/// `[simulation]`: everything about the run that is not a plant's.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulationSection {
    #[serde(default)]
    pub(crate) t0: f64,
    pub(crate) duration: f64,
    pub(crate) control_rate: f64,
    /// Deprecated: `[plant.analytic] step`.
    pub(crate) plant_step: Option<f64>,
    /// Deprecated: `[plant.rapier] step`.
    pub(crate) rapier_step: Option<f64>,
    #[serde(default)]
    pub(crate) saturation: bool,
    pub(crate) record_rate: f64,
    pub(crate) max_speed: f64,
    pub(crate) transient_end: f64,
    pub(crate) reach_band: f64,
    pub(crate) measurement_noise: Option<NoiseSection>,
    #[serde(default)]
    pub(crate) strict_limits: bool,
}

/// `[simulation.measurement_noise]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoiseSection {
    pub(crate) q: f64,
    pub(crate) dq: f64,
    pub(crate) seed: u64,
}

/// `[plant.<name>]`: each plant's own table, parsed by that plant's settings type.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlantSection {
    pub(crate) analytic: Option<AnalyticSettings>,
    pub(crate) rapier: Option<RapierSettings>,
}
