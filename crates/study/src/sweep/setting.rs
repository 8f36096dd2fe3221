//! The scalar settings a sweep axis can vary, and how a value of each changes a case.

use control::{LawConfig, MeasurementNoise, Reference};
use dynamics::{JointKind, Model};

use crate::plant_kind::PlantKind;
use crate::scenario::Scenario;

/// One scalar setting of a case.
#[derive(Clone, Debug, PartialEq)]
pub enum Setting {
    /// `simulation.duration`, s.
    Duration,
    /// `simulation.control_rate`, Hz.
    ControlRate,
    /// `simulation.max_speed`, rad/s.
    MaxSpeed,
    /// `plant.step`: the chosen plant's largest step, s.
    PlantStep,
    /// `initial_state.q_offset_deg`: every revolute joint starts this far from the reference, deg.
    InitialOffsetDeg,
    /// `perturbation.scale`: every perturbation amplitude times this.
    PerturbationScale,
    /// `measurement_noise.q`, rad (uniform, +-).
    NoiseQ,
    /// `measurement_noise.dq`, rad/s (uniform, +-).
    NoiseDq,
    /// `payload.mass`: kg added to the last body at its centre of mass, in the plant only (the
    /// controllers' model does not know it).
    PayloadMass,
    /// `payload.mass_fraction`: a payload of this fraction of the moving bodies' total mass
    /// (added to `payload.mass` when both are given), so that one value means the same load on
    /// arms of any size.
    PayloadMassFraction,
    /// `payload.inertia`: kg m^2 of isotropic rotational inertia about the payload's centre (at
    /// the last body's centre of mass), in the plant only; combines with `payload.mass`.
    PayloadInertia,
    /// `model_error.friction`: the relative error e of the controllers' model's viscous
    /// friction (every joint's damping times 1 + e); the plant keeps the true friction.
    FrictionError,
    /// `model_error.inertia`: the relative error e of the model the controllers are given
    /// (every mass and inertia times 1 + e); the plant keeps the true model. Model-free laws
    /// (the proposed law) do not use it.
    ModelError,
    /// `simulation.saturation`: every joint's torque clamped at this multiple of its URDF
    /// effort rating (0: no saturation).
    Saturation,
    /// `perturbation.step`: a step torque of this fraction of each joint's URDF effort rating,
    /// from the middle of the run (t0 + duration / 2) on, added to the scenario's
    /// perturbation.
    StepDisturbance,
    /// `controllers.<label>.<gain>` (every joint's gain set to the value) or
    /// `controllers.<label>.<gain>_scale` (every joint's gain multiplied by it).
    Gain {
        /// The controller's label.
        controller: String,
        /// The gain's name, as the scenario file writes it.
        gain: String,
        /// Multiply instead of set.
        scale: bool,
    },
}

/// The keys a sweep accepts, for error messages.
pub const SETTING_KEYS: &str = "simulation.duration, simulation.control_rate, simulation.max_speed, plant.step, \
     simulation.saturation, initial_state.q_offset_deg, perturbation.scale, perturbation.step, measurement_noise.q, measurement_noise.dq, \
     payload.mass, payload.mass_fraction, payload.inertia, model_error.inertia, model_error.friction, controllers.<label>.<gain>, controllers.<label>.<gain>_scale";

impl Setting {
    /// The unit of the setting's values, for axis labels (`""`: dimensionless).
    pub fn unit(&self) -> &'static str {
        match self {
            Setting::Duration | Setting::PlantStep => "s",
            Setting::ControlRate => "Hz",
            Setting::MaxSpeed | Setting::NoiseDq => "rad/s",
            Setting::InitialOffsetDeg => "deg",
            Setting::NoiseQ => "rad",
            Setting::PayloadMass => "kg",
            Setting::PayloadMassFraction => "x arm mass",
            Setting::PayloadInertia => "kg m^2",
            Setting::PerturbationScale
            | Setting::ModelError
            | Setting::FrictionError
            | Setting::Gain { .. } => "",
            Setting::Saturation => "x effort",
            Setting::StepDisturbance => "x effort",
        }
    }

    /// The setting a key names, with `labels` the controllers' labels.
    pub fn parse(key: &str, labels: &[String]) -> Result<Self, String> {
        Ok(match key {
            "simulation.duration" => Setting::Duration,
            "simulation.control_rate" => Setting::ControlRate,
            "simulation.max_speed" => Setting::MaxSpeed,
            "plant.step" => Setting::PlantStep,
            "initial_state.q_offset_deg" => Setting::InitialOffsetDeg,
            "perturbation.scale" => Setting::PerturbationScale,
            "measurement_noise.q" => Setting::NoiseQ,
            "measurement_noise.dq" => Setting::NoiseDq,
            "payload.mass" => Setting::PayloadMass,
            "payload.mass_fraction" => Setting::PayloadMassFraction,
            "payload.inertia" => Setting::PayloadInertia,
            "model_error.inertia" => Setting::ModelError,
            "model_error.friction" => Setting::FrictionError,
            "simulation.saturation" => Setting::Saturation,
            "perturbation.step" => Setting::StepDisturbance,
            _ => {
                let Some(rest) = key.strip_prefix("controllers.") else {
                    return Err(format!("expected one of {SETTING_KEYS}"));
                };
                let Some((controller, gain)) = rest.split_once('.') else {
                    return Err("expected controllers.<label>.<gain>".into());
                };
                if !labels.iter().any(|l| l == controller) {
                    return Err(format!(
                        "a controller label of the sweep ({})",
                        labels.join(", ")
                    ));
                }
                let (gain, scale) = match gain.strip_suffix("_scale") {
                    Some(g) => (g, true),
                    None => (gain, false),
                };
                Setting::Gain {
                    controller: controller.to_string(),
                    gain: gain.to_string(),
                    scale,
                }
            }
        })
    }
}

/// A case ready to run: its scenario (settings, task, plants), the plant's model and the
/// controllers' model, and each controller's gains.
#[derive(Clone, Debug)]
pub(crate) struct CaseSetup {
    pub(crate) scenario: Scenario,
    pub(crate) plant_model: Model,
    pub(crate) controller_model: Model,
    pub(crate) laws: Vec<(String, LawConfig)>,
}

/// Applies `values` (one per setting) to the base scenario and controllers; `case_seed` seeds
/// the measurement noise. An error says which setting and value cannot apply.
pub(crate) fn apply(
    base: &Scenario,
    laws: &[(String, LawConfig)],
    plant: PlantKind,
    settings: &[Setting],
    values: &[f64],
    case_seed: u64,
) -> Result<CaseSetup, String> {
    let mut scenario = base.clone();
    let mut laws = laws.to_vec();
    let mut plant_model = base.model.clone();
    let mut controller_model = base.model.clone();
    let n = base.model.dof();
    // The duration first: the control period must fit in it.
    // The perturbation's scale before the step that adds to it.
    let order = |s: &Setting| match s {
        Setting::Duration => 0,
        Setting::ControlRate => 1,
        Setting::StepDisturbance => 3,
        _ => 2,
    };
    let efforts = || -> Result<Vec<f64>, String> {
        base.model
            .joints()
            .iter()
            .map(|j| {
                if j.limits.effort.is_finite() && j.limits.effort > 0.0 {
                    Ok(j.limits.effort)
                } else {
                    Err(format!(
                        "joint `{}` has effort {} in its URDF: expected a rating > 0",
                        j.name, j.limits.effort
                    ))
                }
            })
            .collect()
    };
    // payload.mass and payload.inertia: one payload of both, attached after the loop.
    let (mut payload_mass, mut payload_inertia) = (None, None);
    let mut indices: Vec<usize> = (0..settings.len()).collect();
    indices.sort_by_key(|&i| order(&settings[i]));
    for i in indices {
        let (setting, value) = (&settings[i], values[i]);
        let err = |e: String| format!("{setting:?} = {value}: {e}");
        match setting {
            Setting::Duration => scenario
                .set_duration(value)
                .map_err(|e| err(e.to_string()))?,
            Setting::ControlRate => scenario
                .set_control_rate(value)
                .map_err(|e| err(e.to_string()))?,
            Setting::MaxSpeed => {
                scenario.config.max_speed = crate::scenario::settings::positive(value, "rad/s")
                    .map_err(|e| err(e.to_string()))?
            }
            Setting::PlantStep => {
                let step = crate::scenario::settings::positive(value, "s")
                    .map_err(|e| err(e.to_string()))?;
                plant.set_step(&mut scenario.plants, step);
            }
            Setting::InitialOffsetDeg => {
                let mut r0 = Reference::zeros(n);
                scenario.task.trajectory.sample(scenario.config.t0, &mut r0);
                for (k, joint) in base.model.joints().iter().enumerate() {
                    if joint.kind == JointKind::Revolute {
                        scenario.task.q0[k] = r0.q[k] + value.to_radians();
                    }
                }
            }
            Setting::PerturbationScale => {
                scenario.task.perturbation = base.task.perturbation.scaled(value);
            }
            Setting::NoiseQ | Setting::NoiseDq => {
                let mut noise =
                    scenario
                        .config
                        .measurement_noise
                        .clone()
                        .unwrap_or(MeasurementNoise {
                            q: 0.0,
                            dq: 0.0,
                            seed: case_seed,
                        });
                let v = crate::scenario::settings::non_negative(value)
                    .map_err(|e| err(e.to_string()))?;
                if *setting == Setting::NoiseQ {
                    noise.q = v;
                } else {
                    noise.dq = v;
                }
                noise.seed = case_seed;
                scenario.config.measurement_noise = Some(noise);
            }
            Setting::Saturation => {
                let factor = crate::scenario::settings::non_negative(value)
                    .map_err(|e| err(e.to_string()))?;
                scenario.config.saturation = if factor == 0.0 {
                    None
                } else {
                    Some(efforts().map_err(err)?.iter().map(|e| e * factor).collect())
                };
            }
            Setting::StepDisturbance => {
                if !value.is_finite() {
                    return Err(err("expected a finite fraction".into()));
                }
                let start = scenario.config.t0 + scenario.config.duration / 2.0;
                let value = efforts().map_err(err)?.iter().map(|e| e * value).collect();
                scenario
                    .task
                    .perturbation
                    .terms
                    .push(control::PerturbationTerm::Step { start, value });
            }
            Setting::PayloadMass => payload_mass = Some(payload_mass.unwrap_or(0.0) + value),
            Setting::PayloadMassFraction => {
                let total: f64 = base.model.joints().iter().map(|j| j.inertia.mass).sum();
                payload_mass = Some(payload_mass.unwrap_or(0.0) + value * total);
            }
            Setting::PayloadInertia => payload_inertia = Some(value),
            Setting::ModelError => {
                controller_model = controller_model
                    .with_scaled_inertia(1.0 + value)
                    .map_err(|e| err(e.to_string()))?;
            }
            Setting::FrictionError => {
                controller_model = controller_model
                    .with_scaled_damping(1.0 + value)
                    .map_err(|e| err(e.to_string()))?;
            }
            Setting::Gain {
                controller,
                gain,
                scale,
            } => {
                for (label, config) in laws.iter_mut().filter(|(l, _)| l == controller) {
                    *config = with_gain(config, gain, *scale, value, n)
                        .map_err(|e| err(format!("controller `{label}`: {e}")))?;
                }
            }
        }
    }
    if payload_mass.is_some() || payload_inertia.is_some() {
        // The body of the last coordinate's joint (the end effector of a chain).
        let last = base.model.tree_index(n - 1);
        let com = base.model.tree_joints()[last].inertia.com;
        // An error names the first setting given, as the loop's errors do.
        let (setting, value) = match (payload_mass, payload_inertia) {
            (Some(m), _) => (Setting::PayloadMass, m),
            (None, i) => (Setting::PayloadInertia, i.unwrap_or(0.0)),
        };
        plant_model = plant_model
            .with_payload_body(
                last,
                payload_mass.unwrap_or(0.0),
                com,
                payload_inertia.unwrap_or(0.0),
            )
            .map_err(|e| format!("{setting:?} = {value}: {e}"))?;
    }
    scenario.model = plant_model.clone();
    Ok(CaseSetup {
        scenario,
        plant_model,
        controller_model,
        laws,
    })
}

/// `config` with gain `gain` set to `value` on every joint, or multiplied by it, through the
/// scenario file's own form of the gains (so that every law's checks apply).
pub(crate) fn with_gain(
    config: &LawConfig,
    gain: &str,
    scale: bool,
    value: f64,
    n: usize,
) -> Result<LawConfig, String> {
    let mut table = gains_table(config).ok_or("the gains cannot be written as a table")?;
    let Some(entry) = table.get_mut(gain) else {
        let names: Vec<&str> = table.keys().map(String::as_str).collect();
        return Err(format!("no gain `{gain}` (it has {})", names.join(", ")));
    };
    *entry = match (&*entry, scale) {
        (toml::Value::Array(values), true) => toml::Value::Array(
            values
                .iter()
                .map(|v| toml::Value::Float(number(v).unwrap_or(f64::NAN) * value))
                .collect(),
        ),
        (v, true) => toml::Value::Float(number(v).unwrap_or(f64::NAN) * value),
        (toml::Value::Array(_), false) => toml::Value::Array(vec![toml::Value::Float(value); n]),
        (_, false) => toml::Value::Float(value),
    };
    let spec = config
        .respec(toml::Value::Table(table))
        .map_err(|e| e.to_string())?;
    spec.check(n).map_err(|e| e.to_string())
}

/// `config`'s gains as its scenario table, without the `law` key (`None` when they cannot be
/// written as a table).
pub(crate) fn gains_table(config: &LawConfig) -> Option<toml::Table> {
    match toml::Value::try_from(config) {
        Ok(toml::Value::Table(mut t)) => {
            t.remove("law");
            Some(t)
        }
        _ => None,
    }
}

/// A TOML number (float or integer) as f64.
pub(crate) fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}
