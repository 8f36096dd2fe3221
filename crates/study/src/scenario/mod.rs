//! Scenario files (TOML): model, trajectory, perturbation, initial state, sampling, duration,
//! each plant's settings, and the controllers with their gains. Unknown keys are errors; every
//! value is checked once, here, with errors that name the file, the key and the value.

mod file;
mod initial_state;
pub mod settings;

use std::path::{Path, PathBuf};

use control::{
    LawConfig, LawSpec, MeasurementNoise, Perturbation, Reference, Registry, RegistryError,
    SimulationConfig, TrackingTask,
};
use dynamics::Model;

use crate::error::ScenarioError;
use crate::plant_kind::PlantSettings;
use file::{ScenarioFile, SimulationSection};
use settings::SettingError;

/// A loaded, checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file.
    pub path: PathBuf,
    /// The scenario's name (the `name` key).
    pub name: String,
    /// The `description` key.
    pub description: String,
    /// The URDF file, resolved against the scenario's folder.
    pub urdf: PathBuf,
    /// The model, with the scenario's locked joints, damping and armature.
    pub model: Model,
    /// The trajectory, the perturbation and the initial state.
    pub task: TrackingTask,
    /// How to run.
    pub config: SimulationConfig,
    /// Each plant's settings.
    pub plants: PlantSettings,
    /// The controllers, gains checked for the model.
    pub controllers: Vec<LawConfig>,
    /// Where the trajectory leaves the URDF's ratings (when not strict), and deprecated keys.
    pub warnings: Vec<String>,
    /// `[model] package_paths`: where `package://NAME` meshes are, folders resolved against
    /// the scenario's folder (checked to exist).
    pub package_paths: Vec<(String, PathBuf)>,
}

/// Names the file and the key of a setting error.
pub(crate) fn at(path: &Path, key: &str) -> impl Fn(SettingError) -> ScenarioError {
    move |e| ScenarioError::Invalid {
        path: path.to_path_buf(),
        line: None,
        key: key.to_string(),
        value: e.value,
        expected: e.expected,
    }
}

/// The law of a `[[controllers]]` table (its `law` key) with the table's other keys as its
/// gains, from `registry`, each gain the table leaves out at the law's default
/// ([`control::Law::default_spec`]); the error is the key at fault (relative to the table), the value
/// and what was expected.
pub fn law_spec(
    registry: &Registry,
    table: &toml::Table,
) -> Result<LawSpec, (String, String, String)> {
    let names = || format!("one of {}", registry.names().join(", "));
    let name = match table.get("law") {
        Some(toml::Value::String(name)) => name,
        Some(other) => return Err(("law".into(), other.to_string(), names())),
        None => return Err(("law".into(), "(missing)".into(), names())),
    };
    let mut gains = table.clone();
    gains.remove("law");
    // A gain the table leaves out takes the law's documented default (`law = "pid"` alone is
    // the law with its default gains); a misspelt key is still refused by the law's spec.
    if let Ok(default) = registry.default_spec(name)
        && let Ok(toml::Value::Table(defaults)) = toml::Value::try_from(&default)
    {
        for (key, value) in defaults.into_iter().filter(|(key, _)| key != "law") {
            gains.entry(key).or_insert(value);
        }
    }
    registry
        .spec(name, toml::Value::Table(gains))
        .map_err(|e| match e {
            RegistryError::Unknown { .. } => ("law".into(), format!("\"{name}\""), names()),
            RegistryError::Spec { law, message } => (
                String::new(),
                message.trim().to_string(),
                format!("the gains of law `{law}`"),
            ),
            other => (String::new(), other.to_string(), "a known law".into()),
        })
}

impl Scenario {
    /// Loads and checks a scenario file whose laws are the built-in ones.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::load_with(path, Registry::builtin())
    }

    /// Loads and checks a scenario file whose `[[controllers]]` name laws of `registry`.
    pub fn load_with(path: impl AsRef<Path>, registry: &Registry) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_with(&text, path, registry)
    }

    /// Parses scenario text whose laws are the built-in ones; `path` names it in errors and
    /// anchors the relative URDF path. An out-of-range value's error names the line of its
    /// key.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        Self::from_toml_with(text, path, Registry::builtin())
    }

    /// [`Scenario::from_toml`] with the laws of `registry`.
    pub fn from_toml_with(
        text: &str,
        path: &Path,
        registry: &Registry,
    ) -> Result<Self, ScenarioError> {
        Self::parse(text, path, registry).map_err(|e| match e {
            ScenarioError::Invalid {
                path,
                line: None,
                key,
                value,
                expected,
            } => ScenarioError::Invalid {
                line: key_line(text, &key),
                path,
                key,
                value,
                expected,
            },
            other => other,
        })
    }

    fn parse(text: &str, path: &Path, registry: &Registry) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|source| ScenarioError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let urdf = base.join(&file.model.urdf);
        let mut package_paths = Vec::new();
        for (name, dir) in &file.model.package_paths {
            let dir = base.join(dir);
            if !dir.is_dir() {
                return Err(ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    line: None,
                    key: format!("model.package_paths.{name}"),
                    value: dir.display().to_string(),
                    expected: "an existing folder (relative to the scenario file)".into(),
                });
            }
            package_paths.push((name.clone(), dir));
        }
        let model = load_model(&file, &urdf, &package_paths, path)?;
        let n = model.dof();
        let invalid = |key: &str, value: String, expected: String| ScenarioError::Invalid {
            path: path.to_path_buf(),
            line: None,
            key: key.to_string(),
            value,
            expected,
        };

        let trajectory = file.trajectory.clone();
        let dof = trajectory
            .validate()
            .map_err(|e| invalid("trajectory", e.to_string(), "a valid trajectory".into()))?;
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

        let mut warnings: Vec<String> = model.warnings().iter().map(|w| w.to_string()).collect();
        let sim = &file.simulation;
        let config = simulation_config(sim, &model, path)?;
        let plants = plant_settings(&file, config.control_period, path, &mut warnings)?;

        let mut r0 = Reference::zeros(n);
        trajectory.sample(sim.t0, &mut r0);
        let (q0, dq0) = initial_state::resolve(&file.initial_state, &r0, path)?;
        warnings.extend(
            trajectory
                .check_limits(&model, sim.t0, sim.t0 + sim.duration, sim.strict_limits)
                .map_err(|e| {
                    invalid(
                        "trajectory",
                        e.to_string(),
                        "a trajectory inside the URDF's ratings".into(),
                    )
                })?
                .iter()
                .map(|e| e.to_string()),
        );

        // A start outside a joint's range, as a trajectory that leaves it: a warning, an error
        // with `strict_limits` (the ranges are ratings; no plant here has joint stops).
        for (joint, &q) in model.joints().iter().zip(&q0) {
            let l = &joint.limits;
            let slack = 1e-9 * (l.upper - l.lower).abs().max(1.0);
            if l.has_finite_range() && !(q >= l.lower - slack && q <= l.upper + slack) {
                let unit = joint.kind.position_unit();
                let what = format!(
                    "initial_state: joint `{}` starts at {q} {unit}, outside its range [{}, {}] {unit}",
                    joint.name, l.lower, l.upper
                );
                if sim.strict_limits {
                    return Err(invalid(
                        "initial_state",
                        format!("joint `{}` at {q} {unit}", joint.name),
                        format!(
                            "a start inside the joint's range [{}, {}] {unit} (strict_limits = true)",
                            l.lower, l.upper
                        ),
                    ));
                }
                warnings.push(what);
            }
        }

        if file.controllers.is_empty() {
            return Err(invalid(
                "controllers",
                "[]".into(),
                "at least one controller".into(),
            ));
        }
        let controllers = file
            .controllers
            .iter()
            .enumerate()
            .map(|(i, table)| {
                let spec = law_spec(registry, table).map_err(|(key, value, expected)| {
                    let key = match key.as_str() {
                        "" => format!("controllers[{i}]"),
                        key => format!("controllers[{i}].{key}"),
                    };
                    invalid(&key, value, expected)
                })?;
                spec.check(n).map_err(|e| {
                    invalid(&format!("controllers[{i}].{}", e.gain), e.value, e.expected)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;

        Ok(Self {
            path: path.to_path_buf(),
            name: file.name,
            description: file.description,
            urdf,
            model,
            task: TrackingTask {
                trajectory,
                perturbation,
                q0,
                dq0,
            },
            config,
            plants,
            controllers,
            warnings,
            package_paths,
        })
    }

    /// The scenario's controller of law `law`, if it has one.
    pub fn controller(&self, law: &str) -> Option<&LawConfig> {
        self.controllers.iter().find(|c| c.name() == law)
    }

    /// Changes the duration (s). When the run would end before the steady-state window starts,
    /// the window becomes the run's last fifth.
    pub fn set_duration(&mut self, duration: f64) -> Result<(), SettingError> {
        let duration = settings::duration(duration)?;
        settings::control_rate(1.0 / self.config.control_period, duration)?;
        self.config.duration = duration;
        // The steady-state window must hold samples: when the new run ends before the old
        // window starts, the window becomes the run's last fifth.
        let end = self.config.t0 + duration;
        if self.config.transient_end >= end {
            self.config.transient_end = self.config.t0 + 0.8 * duration;
        }
        Ok(())
    }

    /// Moves the run's start to `t0` (s): another stretch of the same reference. The initial
    /// state keeps its offset from the reference, and the steady-state window and every
    /// perturbation term's switch-on time move with the start.
    pub fn set_start(&mut self, t0: f64) -> Result<(), SettingError> {
        if !t0.is_finite() {
            return Err(SettingError {
                value: t0.to_string(),
                expected: "a finite start time, s".into(),
            });
        }
        let shift = t0 - self.config.t0;
        let n = self.model.dof();
        let mut old = Reference::zeros(n);
        let mut new = Reference::zeros(n);
        self.task.trajectory.sample(self.config.t0, &mut old);
        self.task.trajectory.sample(t0, &mut new);
        for i in 0..n {
            self.task.q0[i] += new.q[i] - old.q[i];
            self.task.dq0[i] += new.dq[i] - old.dq[i];
        }
        self.config.t0 = t0;
        self.config.transient_end += shift;
        for term in &mut self.task.perturbation.terms {
            match term {
                control::PerturbationTerm::Sinusoid { start, .. }
                | control::PerturbationTerm::Step { start, .. }
                | control::PerturbationTerm::Noise { start, .. } => *start += shift,
            }
        }
        Ok(())
    }

    /// Changes the control rate (Hz); the plants' steps are cut to the new period when the
    /// plant is built. Set the recording rate after it.
    pub fn set_control_rate(&mut self, rate: f64) -> Result<(), SettingError> {
        self.config.control_period = settings::control_rate(rate, self.config.duration)?;
        Ok(())
    }

    /// Changes the recording rate (Hz), at most the control rate.
    pub fn set_record_rate(&mut self, rate: f64) -> Result<(), SettingError> {
        self.config.record_every = settings::record_rate(rate, self.config.control_period)?;
        Ok(())
    }
}

/// The line (1-based) where the dotted `key` (`simulation.max_speed`, `controllers[1].kv`,
/// `perturbation[0]`) is written in `text`: the key's own line when it is found in its table,
/// else the table's header. `None` when the table is not written (a default).
fn key_line(text: &str, key: &str) -> Option<usize> {
    let parts: Vec<&str> = key.split('.').collect();
    // `plant.analytic.step` is key `step` of table `[plant.analytic]`; `model.lock.j1` is key
    // `lock` of `[model]`: the longest table written in the file wins.
    (1..parts.len().max(2)).rev().find_map(|split| {
        line_in_table(
            text,
            &parts[..split.min(parts.len())],
            parts.get(split).copied(),
        )
    })
}

/// The line of `leaf` in the table `table` (a dotted path, its first part possibly indexed as
/// `controllers[1]`), or of the table's header when `leaf` is absent or not written there.
fn line_in_table(text: &str, table: &[&str], leaf: Option<&str>) -> Option<usize> {
    let joined = table.join(".");
    let (name, index) = match joined.split_once('[') {
        Some((name, rest)) => {
            let (i, tail) = rest.split_once(']').unwrap_or((rest, ""));
            (format!("{name}{tail}"), i.parse::<usize>().ok())
        }
        None => (joined.clone(), None),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut seen = 0;
    let header = lines.iter().position(|l| {
        let t = l.split('#').next().unwrap_or("").trim();
        if t == format!("[{name}]") || t == format!("[[{name}]]") {
            seen += 1;
            index.is_none_or(|i| seen == i + 1)
        } else {
            false
        }
    })?;
    let Some(leaf) = leaf else {
        return Some(header + 1);
    };
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    let found = lines[header + 1..]
        .iter()
        .take_while(|l| !l.trim_start().starts_with('['))
        .position(|l| {
            l.trim_start()
                .strip_prefix(leaf)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        });
    Some(found.map_or(header + 1, |k| header + 2 + k))
}

/// The URDF, with the scenario's damping and armature; `package_paths` (resolved) find the
/// meshes of an inertia from geometry.
fn load_model(
    file: &ScenarioFile,
    urdf: &Path,
    package_paths: &[(String, PathBuf)],
    path: &Path,
) -> Result<Model, ScenarioError> {
    let model_err = |source| ScenarioError::Model {
        path: path.to_path_buf(),
        source,
    };
    let inertia_from_geometry = match file.model.inertia_from_geometry {
        None => None,
        Some(section) => {
            let mode = match (section.density, section.mass) {
                (Some(d), None) => dynamics::InertiaFromGeometry::Density(d),
                (None, Some(m)) => dynamics::InertiaFromGeometry::TotalMass(m),
                (d, m) => {
                    return Err(ScenarioError::Invalid {
                        path: path.to_path_buf(),
                        line: None,
                        key: "model.inertia_from_geometry".into(),
                        value: format!("density = {d:?}, mass = {m:?}"),
                        expected: "exactly one of `density` (kg/m^3) and `mass` (kg)".into(),
                    });
                }
            };
            mode.check().map_err(|why| ScenarioError::Invalid {
                path: path.to_path_buf(),
                line: None,
                key: "model.inertia_from_geometry".into(),
                value: format!("{mode:?}"),
                expected: why,
            })?;
            Some(mode)
        }
    };
    let packages = dynamics::PackagePaths::from_env().with_packages(package_paths);
    let options = dynamics::UrdfOptions {
        balance_inertia: file.model.balance_inertia,
        inertia_from_geometry,
        packages,
    };
    let mut model = Model::from_urdf_file_with(urdf, &options).map_err(model_err)?;
    if !file.model.lock.is_empty() {
        let lock: Vec<(&str, f64)> = file
            .model
            .lock
            .iter()
            .map(|(name, &value)| (name.as_str(), value))
            .collect();
        model = model.locked(&lock).map_err(model_err)?;
    }
    let n = model.dof();
    let per_joint = |key: &str, g: &control::Gain| -> Result<Vec<f64>, ScenarioError> {
        let v = match g {
            control::Gain::Scalar(x) => vec![*x; n],
            control::Gain::PerJoint(v) => v.clone(),
        };
        if v.len() != n {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                line: None,
                key: key.into(),
                value: format!("{v:?}"),
                expected: format!("one value or {n} values (one per joint)"),
            });
        }
        for &x in &v {
            settings::non_negative(x).map_err(at(path, key))?;
        }
        Ok(v)
    };
    if let Some(d) = &file.model.damping {
        model
            .set_damping(&per_joint("model.damping", d)?)
            .map_err(model_err)?;
    }
    if let Some(a) = &file.model.armature {
        model
            .set_armature(&per_joint("model.armature", a)?)
            .map_err(model_err)?;
    }
    Ok(model)
}

/// `[simulation]`, checked.
fn simulation_config(
    sim: &SimulationSection,
    model: &Model,
    path: &Path,
) -> Result<SimulationConfig, ScenarioError> {
    let t0 = settings::time(sim.t0).map_err(at(path, "simulation.t0"))?;
    let duration = settings::duration(sim.duration).map_err(at(path, "simulation.duration"))?;
    let control_period = settings::control_rate(sim.control_rate, duration)
        .map_err(at(path, "simulation.control_rate"))?;
    let record_every = settings::record_rate(sim.record_rate, control_period)
        .map_err(at(path, "simulation.record_rate"))?;
    let max_speed =
        settings::positive(sim.max_speed, "rad/s").map_err(at(path, "simulation.max_speed"))?;
    let reach_band =
        settings::positive(sim.reach_band, "").map_err(at(path, "simulation.reach_band"))?;
    let transient_end =
        settings::time(sim.transient_end).map_err(at(path, "simulation.transient_end"))?;
    if transient_end >= t0 + duration {
        return Err(ScenarioError::Invalid {
            path: path.to_path_buf(),
            line: None,
            key: "simulation.transient_end".into(),
            value: transient_end.to_string(),
            expected: format!(
                "a time before the end of the run (t0 + duration = {} s), so that the steady-state window holds samples",
                t0 + duration
            ),
        });
    }
    let measurement_noise = match &sim.measurement_noise {
        None => None,
        Some(nz) => Some(MeasurementNoise {
            q: settings::non_negative(nz.q).map_err(at(path, "simulation.measurement_noise.q"))?,
            dq: settings::non_negative(nz.dq)
                .map_err(at(path, "simulation.measurement_noise.dq"))?,
            seed: nz.seed,
        }),
    };
    if sim.saturation && model.joints().iter().all(|j| !j.limits.effort.is_finite()) {
        return Err(ScenarioError::Invalid {
            path: path.to_path_buf(),
            line: None,
            key: "simulation.saturation".into(),
            value: "true".into(),
            expected: "a model with a rated effort on some joint (every joint's URDF <limit effort> is 0 or absent, which means unlimited: nothing would be saturated); set the efforts in the URDF or saturation = false".into(),
        });
    }
    Ok(SimulationConfig {
        t0,
        duration,
        control_period,
        record_every,
        tail_samples: control::DEFAULT_TAIL_SAMPLES,
        saturation: sim
            .saturation
            .then(|| model.joints().iter().map(|j| j.limits.effort).collect()),
        measurement_noise,
        max_speed,
        transient_end,
        reach_band,
    })
}

/// `[plant.analytic]`, `[plant.rapier]` and the deprecated `simulation.plant_step`,
/// `simulation.rapier_step`, checked against the control period.
fn plant_settings(
    file: &ScenarioFile,
    control_period: f64,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<PlantSettings, ScenarioError> {
    let sim = &file.simulation;
    // A deprecated key beside the table that replaced it: which one holds would be a guess.
    for (old, new, given, table) in [
        (
            "simulation.plant_step",
            "plant.analytic",
            sim.plant_step.is_some(),
            file.plant.analytic.is_some(),
        ),
        (
            "simulation.rapier_step",
            "plant.rapier",
            sim.rapier_step.is_some(),
            file.plant.rapier.is_some(),
        ),
    ] {
        if given && table {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                line: None,
                key: old.into(),
                value: format!("set, beside a [{new}] table"),
                expected: format!(
                    "one of them: `step` in [{new}] (the deprecated `{old}` cannot be set beside it)"
                ),
            });
        }
    }
    let mut plants = PlantSettings {
        analytic: file.plant.analytic.clone().unwrap_or_default(),
        rapier: file.plant.rapier.clone().unwrap_or_default(),
    };
    for (old, new, value, slot) in [
        (
            "simulation.plant_step",
            "plant.analytic.step",
            sim.plant_step,
            &mut plants.analytic.step,
        ),
        (
            "simulation.rapier_step",
            "plant.rapier.step",
            sim.rapier_step,
            &mut plants.rapier.step,
        ),
    ] {
        if let Some(v) = value {
            warnings.push(format!(
                "{}: `{old}` is deprecated; write `step` in [{}] instead",
                path.display(),
                new.trim_end_matches(".step")
            ));
            *slot = v;
        }
    }
    // The deprecated `plant_step` was also the rapier step when `rapier_step` was absent.
    if let (Some(v), None, None) = (sim.plant_step, sim.rapier_step, &file.plant.rapier) {
        plants.rapier.step = v;
    }
    settings::plant_step(plants.analytic.step, control_period)
        .map_err(at(path, "plant.analytic.step"))?;
    settings::plant_step(plants.rapier.step, control_period)
        .map_err(at(path, "plant.rapier.step"))?;
    Ok(plants)
}
