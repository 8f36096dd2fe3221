//! Scenario files (TOML): model, trajectory, perturbation, initial state, sampling, duration,
//! and the controllers with their gains. Unknown keys are errors; every value is range-checked
//! after parsing, with errors that name the file and the key.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::controller::{ControlError, Controller};
use crate::controllers::{
    ComputedTorque, ComputedTorqueGains, PdGravity, PdGravityGains, Proposed, ProposedGains,
    Sfssmc, SfssmcGains, SlotineLi, SlotineLiGains,
};
use crate::model::Model;
use crate::perturbation::{Perturbation, PerturbationTerm};
use crate::simulation::{MeasurementNoise, SimulationConfig};
use crate::trajectory::{Reference, Trajectory};

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario file {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("scenario {path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("scenario {path}: `{key}` = {value}: expected {expected}")]
    Invalid {
        path: PathBuf,
        key: String,
        value: String,
        expected: String,
    },
    #[error("scenario {path}: model: {source}")]
    Model {
        path: PathBuf,
        #[source]
        source: crate::error::ModelError,
    },
    #[error("scenario {path}: {source}")]
    Controller {
        path: PathBuf,
        #[source]
        source: ControlError,
    },
}

/// A gain given as one value for every joint or as one value per joint.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Gain {
    Scalar(f64),
    PerJoint(Vec<f64>),
}

impl Gain {
    fn per_joint(&self, n: usize) -> Vec<f64> {
        match self {
            Gain::Scalar(v) => vec![*v; n],
            Gain::PerJoint(v) => v.clone(),
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// The URDF, relative to the scenario file.
    pub urdf: PathBuf,
    /// Overrides the URDF's joint damping, N m s/rad.
    pub damping: Option<Gain>,
    /// Rotor inertia per joint, kg m^2.
    pub armature: Option<Gain>,
}

/// q(t0) = q_d(t0) + q_offset_deg (degrees) and dq(t0) = dq_d(t0) + dq_offset, or absolute
/// `q`, `dq`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialStateSection {
    pub q_offset_deg: Option<Gain>,
    pub dq_offset: Option<Gain>,
    pub q: Option<Vec<f64>>,
    pub dq: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    #[serde(default)]
    pub t0: f64,
    /// s.
    pub duration: f64,
    /// Control sampling rate, Hz.
    pub control_rate: f64,
    /// Largest integration step of the analytic plant's RK4, s.
    pub plant_step: f64,
    /// Largest step of the rapier plant, s (default: `plant_step`).
    pub rapier_step: Option<f64>,
    /// Clamp the torque at the URDF's rated effort.
    #[serde(default)]
    pub saturation: bool,
    /// Recording rate, Hz (at most the control rate).
    pub record_rate: f64,
    /// Speed bound for divergence, rad/s.
    pub max_speed: f64,
    /// The steady-state error is measured after this time, s.
    pub transient_end: f64,
    /// Band of ||s|| for the reaching time.
    pub reach_band: f64,
    pub measurement_noise: Option<NoiseSection>,
    /// Reject a trajectory that leaves the URDF's ratings (otherwise: warnings).
    #[serde(default)]
    pub strict_limits: bool,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSection {
    pub q: f64,
    pub dq: f64,
    pub seed: u64,
}

/// A controller and its gains.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSection {
    Proposed {
        lambda: Gain,
        kv: Gain,
        kp: Gain,
        lambda_s: Gain,
        mu_s: Gain,
    },
    Sfssmc {
        delta: f64,
        gamma1: f64,
        gamma2: f64,
        alpha: f64,
        r: f64,
        beta: f64,
        c1: Gain,
        c2: Gain,
        k1: Gain,
        k2: Gain,
        nu1: f64,
        nu2: f64,
        a0: f64,
        a1: f64,
    },
    PdGravity {
        kp: Gain,
        kd: Gain,
        lambda: Gain,
    },
    ComputedTorque {
        kp: Gain,
        kd: Gain,
        lambda: Gain,
    },
    SlotineLi {
        lambda: Gain,
        k: Gain,
        phi: Gain,
    },
}

/// Every law this crate implements, by its command-line name.
pub const KNOWN_LAWS: [&str; 5] = [
    "proposed",
    "sfssmc",
    "pd_gravity",
    "computed_torque",
    "slotine_li",
];

impl ControllerSection {
    /// Default gains for a law that a scenario does not configure: the paper's for `proposed`
    /// and `sfssmc`; for the baselines, gains chosen for the CRS A465 (this project's choice):
    /// PD + gravity Kp = 400 N m/rad, Kd = 40 N m s/rad; computed torque Kp = 100 1/s^2,
    /// Kd = 20 1/s (critically damped at 10 rad/s); Slotine-Li Lambda = 10 1/s, K = 20 N m,
    /// boundary layer 0.1 rad/s. `None` for an unknown law.
    pub fn default_for(law: &str) -> Option<Self> {
        let g = Gain::Scalar;
        Some(match law {
            "proposed" => {
                let p = ProposedGains::paper();
                ControllerSection::Proposed {
                    lambda: Gain::PerJoint(p.lambda),
                    kv: Gain::PerJoint(p.kv),
                    kp: Gain::PerJoint(p.kp),
                    lambda_s: Gain::PerJoint(p.lambda_s),
                    mu_s: Gain::PerJoint(p.mu_s),
                }
            }
            "sfssmc" => {
                let p = SfssmcGains::paper();
                ControllerSection::Sfssmc {
                    delta: p.delta,
                    gamma1: p.gamma1,
                    gamma2: p.gamma2,
                    alpha: p.alpha,
                    r: p.r,
                    beta: p.beta,
                    c1: Gain::PerJoint(p.c1),
                    c2: Gain::PerJoint(p.c2),
                    k1: Gain::PerJoint(p.k1),
                    k2: Gain::PerJoint(p.k2),
                    nu1: p.nu1,
                    nu2: p.nu2,
                    a0: p.a0,
                    a1: p.a1,
                }
            }
            "pd_gravity" => ControllerSection::PdGravity {
                kp: g(400.0),
                kd: g(40.0),
                lambda: g(10.0),
            },
            "computed_torque" => ControllerSection::ComputedTorque {
                kp: g(100.0),
                kd: g(20.0),
                lambda: g(10.0),
            },
            "slotine_li" => ControllerSection::SlotineLi {
                lambda: g(10.0),
                k: g(20.0),
                phi: g(0.1),
            },
            _ => return None,
        })
    }

    /// The law's name, as used on the command line.
    pub fn law(&self) -> &'static str {
        match self {
            ControllerSection::Proposed { .. } => "proposed",
            ControllerSection::Sfssmc { .. } => "sfssmc",
            ControllerSection::PdGravity { .. } => "pd_gravity",
            ControllerSection::ComputedTorque { .. } => "computed_torque",
            ControllerSection::SlotineLi { .. } => "slotine_li",
        }
    }

    /// The proposed law's gains, when this is the proposed law.
    pub fn proposed_gains(&self, n: usize) -> Option<ProposedGains> {
        match self {
            ControllerSection::Proposed {
                lambda,
                kv,
                kp,
                lambda_s,
                mu_s,
            } => Some(ProposedGains {
                lambda: lambda.per_joint(n),
                kv: kv.per_joint(n),
                kp: kp.per_joint(n),
                lambda_s: lambda_s.per_joint(n),
                mu_s: mu_s.per_joint(n),
            }),
            _ => None,
        }
    }

    /// Builds the controller; the model-based laws get `model` as their nominal model.
    pub fn build(&self, model: &Model) -> Result<Box<dyn Controller>, ControlError> {
        let n = model.dof();
        Ok(match self {
            ControllerSection::Proposed { .. } => Box::new(Proposed::new(
                self.proposed_gains(n).unwrap_or_else(ProposedGains::paper),
            )?),
            ControllerSection::Sfssmc {
                delta,
                gamma1,
                gamma2,
                alpha,
                r,
                beta,
                c1,
                c2,
                k1,
                k2,
                nu1,
                nu2,
                a0,
                a1,
            } => Box::new(Sfssmc::new(
                SfssmcGains {
                    delta: *delta,
                    gamma1: *gamma1,
                    gamma2: *gamma2,
                    alpha: *alpha,
                    r: *r,
                    beta: *beta,
                    c1: c1.per_joint(n),
                    c2: c2.per_joint(n),
                    k1: k1.per_joint(n),
                    k2: k2.per_joint(n),
                    nu1: *nu1,
                    nu2: *nu2,
                    a0: *a0,
                    a1: *a1,
                },
                model.clone(),
            )?),
            ControllerSection::PdGravity { kp, kd, lambda } => Box::new(PdGravity::new(
                PdGravityGains {
                    kp: kp.per_joint(n),
                    kd: kd.per_joint(n),
                    lambda: lambda.per_joint(n),
                },
                model.clone(),
            )?),
            ControllerSection::ComputedTorque { kp, kd, lambda } => Box::new(ComputedTorque::new(
                ComputedTorqueGains {
                    kp: kp.per_joint(n),
                    kd: kd.per_joint(n),
                    lambda: lambda.per_joint(n),
                },
                model.clone(),
            )?),
            ControllerSection::SlotineLi { lambda, k, phi } => Box::new(SlotineLi::new(
                SlotineLiGains {
                    lambda: lambda.per_joint(n),
                    k: k.per_joint(n),
                    phi: phi.per_joint(n),
                },
                model.clone(),
            )?),
        })
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub model: ModelSection,
    pub trajectory: Trajectory,
    #[serde(default)]
    pub perturbation: Vec<PerturbationTerm>,
    pub initial_state: InitialStateSection,
    pub simulation: SimulationSection,
    pub controllers: Vec<ControllerSection>,
}

/// A loaded, checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub path: PathBuf,
    pub name: String,
    pub description: String,
    pub urdf: PathBuf,
    pub model: Model,
    pub trajectory: Trajectory,
    pub perturbation: Perturbation,
    pub q0: Vec<f64>,
    pub dq0: Vec<f64>,
    pub config: SimulationConfig,
    /// The analytic plant's largest RK4 step, s.
    pub plant_step: f64,
    /// The rapier plant's largest step, s.
    pub rapier_step: f64,
    pub controllers: Vec<ControllerSection>,
    /// Where the trajectory leaves the URDF's ratings (when not strict).
    pub warnings: Vec<String>,
}

impl Scenario {
    /// Loads and checks a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses scenario text; `path` names it in errors and anchors the relative URDF path.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let urdf = base.join(&file.model.urdf);
        let model_err = |source| ScenarioError::Model {
            path: path.to_path_buf(),
            source,
        };
        let mut model = Model::from_urdf_file(&urdf).map_err(model_err)?;
        let n = model.dof();
        let invalid = |key: &str, value: String, expected: String| ScenarioError::Invalid {
            path: path.to_path_buf(),
            key: key.to_string(),
            value,
            expected,
        };
        let per_joint = |key: &str, g: &Gain| -> Result<Vec<f64>, ScenarioError> {
            let v = g.per_joint(n);
            if v.len() != n {
                return Err(invalid(
                    key,
                    format!("{v:?}"),
                    format!("one value or {n} values (one per joint)"),
                ));
            }
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(invalid(key, x.to_string(), "finite numbers".into()));
            }
            Ok(v)
        };
        if let Some(d) = &file.model.damping {
            let d = per_joint("model.damping", d)?;
            if let Some(x) = d.iter().find(|x| **x < 0.0) {
                return Err(invalid(
                    "model.damping",
                    x.to_string(),
                    "values >= 0 N m s/rad".into(),
                ));
            }
            model.set_damping(&d).map_err(model_err)?;
        }
        if let Some(a) = &file.model.armature {
            let a = per_joint("model.armature", a)?;
            model.set_armature(&a).map_err(model_err)?;
        }

        let trajectory = file.trajectory.clone();
        let dof = trajectory
            .validate()
            .map_err(|e| invalid("trajectory", format!("{e}"), "a valid trajectory".into()))?;
        if dof != n {
            return Err(invalid(
                "trajectory",
                format!("{dof} joints"),
                format!("{n} joints, as the model"),
            ));
        }

        let perturbation = Perturbation {
            terms: file.perturbation.clone(),
        };
        perturbation.validate(n).map_err(|e| {
            invalid(
                &format!("perturbation[{}]", e.term),
                e.message.clone(),
                "a valid perturbation term".into(),
            )
        })?;

        let sim = &file.simulation;
        let positive = |key: &str, v: f64, unit: &str| -> Result<(), ScenarioError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    key,
                    v.to_string(),
                    format!("a finite value > 0 {unit}"),
                ))
            }
        };
        if !sim.t0.is_finite() {
            return Err(invalid(
                "simulation.t0",
                sim.t0.to_string(),
                "a finite time".into(),
            ));
        }
        positive("simulation.duration", sim.duration, "s")?;
        positive("simulation.control_rate", sim.control_rate, "Hz")?;
        positive("simulation.plant_step", sim.plant_step, "s")?;
        let rapier_step = sim.rapier_step.unwrap_or(sim.plant_step);
        positive("simulation.rapier_step", rapier_step, "s")?;
        if rapier_step > 1.0 / sim.control_rate {
            return Err(invalid(
                "simulation.rapier_step",
                rapier_step.to_string(),
                format!("at most the control period ({} s)", 1.0 / sim.control_rate),
            ));
        }
        positive("simulation.record_rate", sim.record_rate, "Hz")?;
        positive("simulation.max_speed", sim.max_speed, "rad/s")?;
        positive("simulation.reach_band", sim.reach_band, "")?;
        if sim.record_rate > sim.control_rate {
            return Err(invalid(
                "simulation.record_rate",
                sim.record_rate.to_string(),
                format!("at most the control rate ({} Hz)", sim.control_rate),
            ));
        }
        if sim.plant_step > 1.0 / sim.control_rate {
            return Err(invalid(
                "simulation.plant_step",
                sim.plant_step.to_string(),
                format!("at most the control period ({} s)", 1.0 / sim.control_rate),
            ));
        }
        if !sim.transient_end.is_finite() {
            return Err(invalid(
                "simulation.transient_end",
                sim.transient_end.to_string(),
                "a finite time".into(),
            ));
        }
        let measurement_noise = match &sim.measurement_noise {
            None => None,
            Some(nz) => {
                for (key, v) in [
                    ("simulation.measurement_noise.q", nz.q),
                    ("simulation.measurement_noise.dq", nz.dq),
                ] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(invalid(key, v.to_string(), "a finite value >= 0".into()));
                    }
                }
                Some(MeasurementNoise {
                    q: nz.q,
                    dq: nz.dq,
                    seed: nz.seed,
                })
            }
        };
        let config = SimulationConfig {
            t0: sim.t0,
            duration: sim.duration,
            control_period: 1.0 / sim.control_rate,
            record_every: (sim.control_rate / sim.record_rate).round().max(1.0) as usize,
            saturation: sim
                .saturation
                .then(|| model.joints.iter().map(|j| j.limits.effort).collect()),
            measurement_noise,
            max_speed: sim.max_speed,
            transient_end: sim.transient_end,
            reach_band: sim.reach_band,
        };

        // Initial state.
        let mut r0 = Reference::zeros(n);
        trajectory.sample(sim.t0, &mut r0);
        let init = &file.initial_state;
        let q0 = match (&init.q, &init.q_offset_deg) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "initial_state",
                    "both q and q_offset_deg".into(),
                    "one of them".into(),
                ));
            }
            (Some(q), None) => per_joint("initial_state.q", &Gain::PerJoint(q.clone()))?,
            (None, offset) => {
                let off = match offset {
                    Some(o) => per_joint("initial_state.q_offset_deg", o)?,
                    None => vec![0.0; n],
                };
                r0.q.iter()
                    .zip(&off)
                    .map(|(q, o)| q + o.to_radians())
                    .collect()
            }
        };
        let dq0 = match (&init.dq, &init.dq_offset) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "initial_state",
                    "both dq and dq_offset".into(),
                    "one of them".into(),
                ));
            }
            (Some(dq), None) => per_joint("initial_state.dq", &Gain::PerJoint(dq.clone()))?,
            (None, offset) => {
                let off = match offset {
                    Some(o) => per_joint("initial_state.dq_offset", o)?,
                    None => vec![0.0; n],
                };
                r0.dq.iter().zip(&off).map(|(v, o)| v + o).collect()
            }
        };

        let warnings = trajectory
            .check_limits(&model, sim.t0, sim.t0 + sim.duration, sim.strict_limits)
            .map_err(|e| {
                invalid(
                    "trajectory",
                    e.to_string(),
                    "a trajectory inside the URDF's ratings".into(),
                )
            })?
            .iter()
            .map(|e| e.to_string())
            .collect();

        if file.controllers.is_empty() {
            return Err(invalid(
                "controllers",
                "[]".into(),
                "at least one controller".into(),
            ));
        }
        // Build each controller once to check its gains now, with the key in the message.
        for (i, c) in file.controllers.iter().enumerate() {
            c.build(&model).map_err(|source| match source {
                ControlError::Gain {
                    gain,
                    value,
                    expected,
                    ..
                } => invalid(&format!("controllers[{i}].{gain}"), value, expected),
                other => ScenarioError::Controller {
                    path: path.to_path_buf(),
                    source: other,
                },
            })?;
        }

        Ok(Self {
            path: path.to_path_buf(),
            name: file.name,
            description: file.description,
            urdf,
            model,
            trajectory,
            perturbation,
            q0,
            dq0,
            config,
            plant_step: sim.plant_step,
            rapier_step,
            controllers: file.controllers,
            warnings,
        })
    }

    /// The scenario's controller of law `law`, if it has one.
    pub fn controller(&self, law: &str) -> Option<&ControllerSection> {
        self.controllers.iter().find(|c| c.law() == law)
    }
}
