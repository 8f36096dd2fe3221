//! Tuning: a law's gains chosen by an optimiser on a scenario, every candidate run through the
//! sweep runner (all threads, batched lanes) in every constraint case, the same budget for
//! every law. A tune file (TOML, docs/tuning.md) names the base scenario, the law, the gains
//! with their bounds, the objective's weights, the cases, the optimiser, its budget and seed.
//!
//! The search space is [0, 1]^d: each tuned gain maps its box to it, logarithmically where the
//! file says so, one coordinate for a shared gain or one per joint. A candidate outside the box
//! is run at the nearest point of the box and pays 1e3 times its squared distance to it (a
//! simple penalty, so that CMA-ES is pulled back inside). A candidate's objective is the mean
//! over the cases of the weighted metrics; a case where the run does not complete (or, with
//! `within_effort`, exceeds the URDF's effort) costs 1e6 times the share of the run it missed,
//! plus 1e6, so that among failing gains the longer-lived are better and every completing
//! candidate beats every failing one.
//!
//! Gains whose values break the law's own conditions (an exponent pushed out of its interval)
//! make the candidate invalid: every case counts as a run that failed at once.
//!
//! Deterministic: the sweep runner gives every run the same row whatever the thread count or
//! batching, so the same file and seed give the same evaluations, bit for bit. A resumed tune
//! ([`run_tune`]'s `previous`) replays the optimiser on the recorded objectives, checks every
//! recorded candidate against the one it draws, and goes on: it ends with the evaluations an
//! uninterrupted tune gives.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use control::{LawConfig, Registry};
use serde::Deserialize;

use crate::error::{ScenarioError, StudyError};
use crate::optimise::Cmaes;
use crate::plant_kind::PlantKind;
use crate::scenario::Scenario;
use crate::sweep::setting::{gains_table, number};
use crate::sweep::table::invalid_row;
use crate::sweep::{Axis, AxisValues, Setting, Sweep, SweepOptions, SweepRow, run_sweep};

mod table;

pub use table::{evaluations_arrow, evaluations_csv, read_evaluations};

/// One tuned gain: its name in the law's table, its box, and its scale.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedGain {
    /// The gain's name, as the scenario file writes it.
    pub key: String,
    /// The box's lower end (> 0 when `log`).
    pub low: f64,
    /// The box's upper end.
    pub high: f64,
    /// Search the logarithm of the gain (a gain spanning decades).
    #[serde(default)]
    pub log: bool,
    /// One value per joint (else one shared by every joint).
    #[serde(default)]
    pub per_joint: bool,
    /// `low` and `high` are factors on the starting gains (each joint's start times the
    /// factor, so that a shared factor keeps the start's shape across the joints).
    #[serde(default)]
    pub relative: bool,
}

impl TunedGain {
    /// The coordinate's column name: the key, with `_factor` for a relative gain.
    pub fn column(&self) -> String {
        if self.relative {
            format!("{}_factor", self.key)
        } else {
            self.key.clone()
        }
    }
}

/// The objective's weights on the metrics, each averaged over the cases.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    /// On the mean RMSE over the headline joints (the revolute ones, deg; for a model of
    /// prismatic joints only, those, mm).
    #[serde(default)]
    pub rmse: f64,
    /// On the largest max |e| after the transient over the headline joints (deg or mm).
    #[serde(default)]
    pub max_e_after: f64,
    /// On the mean over the joints of the RMS torque (N m or N).
    #[serde(default)]
    pub rms_tau: f64,
    /// On the mean over the joints of the torque's total variation per second.
    #[serde(default)]
    pub tv_tau: f64,
    /// On the largest peak |torque| over the URDF's effort (1: at the rating).
    #[serde(default)]
    pub peak_over_effort: f64,
}

/// The optimiser.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Optimiser {
    /// CMA-ES ([`crate::optimise::Cmaes`]), started at the law's starting gains.
    Cmaes,
    /// Uniform random points of the box: the baseline.
    Random,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TuneFile {
    name: String,
    #[serde(default)]
    description: String,
    scenario: PathBuf,
    law: String,
    #[serde(default)]
    plant: Option<String>,
    #[serde(default = "default_optimiser")]
    optimiser: Optimiser,
    evaluations: usize,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    within_effort: bool,
    #[serde(default)]
    gain: Vec<TunedGain>,
    #[serde(default)]
    gains: Option<String>,
    #[serde(default)]
    spread: Option<f64>,
    objective: Objective,
    #[serde(default)]
    case: Vec<toml::Table>,
}

fn default_optimiser() -> Optimiser {
    Optimiser::Cmaes
}

/// The factor's range of `gains = "every"` when the file gives no `spread`: one decade either
/// side of the start.
pub const DEFAULT_SPREAD: f64 = 10.0;

/// A loaded, checked tune.
#[derive(Clone, Debug)]
pub struct Tune {
    /// The tune file.
    pub path: PathBuf,
    /// The `name` key.
    pub name: String,
    /// The `description` key.
    pub description: String,
    /// The base scenario.
    pub scenario: Scenario,
    /// The law with its starting gains: the scenario's table for it, else the starter's rule
    /// for the scenario's model, else the law's defaults.
    pub start: LawConfig,
    /// The plant every case runs on.
    pub plant: PlantKind,
    /// The tuned gains.
    pub gains: Vec<TunedGain>,
    /// The objective's weights.
    pub objective: Objective,
    /// The constraint cases: each a list of sweep settings and values (none: the scenario
    /// as it is).
    pub cases: Vec<Vec<(String, f64)>>,
    /// The optimiser.
    pub optimiser: Optimiser,
    /// The budget: candidates evaluated (each in every case).
    pub evaluations: usize,
    /// The seed.
    pub seed: u64,
    /// A run beyond the URDF's effort fails its case.
    pub within_effort: bool,
}

/// One evaluated candidate.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Its number, from 0.
    pub index: usize,
    /// The generation it belongs to, from 0.
    pub generation: usize,
    /// The gains as the law's table writes them (the tuned ones changed); `None` when they
    /// break the law's conditions (the rows say why).
    pub config: Option<LawConfig>,
    /// Each tuned coordinate's value (shared gains once, per-joint gains per joint).
    pub values: Vec<f64>,
    /// The objective.
    pub objective: f64,
    /// Whether every case completed (within the effort where asked).
    pub feasible: bool,
    /// Its runs, one per case.
    pub rows: Vec<SweepRow>,
}

fn invalid(path: &Path, key: &str, value: String, expected: String) -> StudyError {
    StudyError::TuneFile {
        path: path.to_path_buf(),
        key: key.to_string(),
        value,
        expected,
    }
}

impl Tune {
    /// Loads and checks a tune file (its scenario's laws the built-in ones).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        Self::load_for(path, None)
    }

    /// Loads and checks a tune file for `law` in place of the file's (`None`: the file's); a
    /// file of `gains = "every"` tunes any law this way.
    pub fn load_for(path: impl AsRef<Path>, law: Option<&str>) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_for(&text, path, law)
    }

    /// Parses tune text; `path` names it in errors and anchors the scenario's path.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, StudyError> {
        Self::from_toml_for(text, path, None)
    }

    /// Parses tune text for `law` in place of the file's (`None`: the file's).
    pub fn from_toml_for(text: &str, path: &Path, law: Option<&str>) -> Result<Self, StudyError> {
        let file: TuneFile = toml::from_str(text).map_err(|e| {
            invalid(
                path,
                "",
                e.message().to_string(),
                "a tune file (docs/tuning.md)".into(),
            )
        })?;
        let mut file = file;
        if let Some(law) = law {
            file.law = law.to_string();
        }
        let folder = path.parent().unwrap_or(Path::new("."));
        let scenario = Scenario::load(folder.join(&file.scenario))?;
        Self::build(path, file, scenario)
    }

    /// A tune of every per-joint gain of `law` on `scenario` (as a file's `gains = "every"`
    /// with `spread`), CMA-ES with `evaluations` and `seed`, on the analytic plant, built in
    /// code (the benchmark's tunes); `path` names it in errors.
    #[allow(clippy::too_many_arguments)]
    pub fn every_gain(
        path: &Path,
        name: &str,
        scenario: Scenario,
        law: &str,
        objective: Objective,
        cases: Vec<toml::Table>,
        evaluations: usize,
        seed: u64,
        spread: f64,
    ) -> Result<Self, StudyError> {
        let file = TuneFile {
            name: name.to_string(),
            description: String::new(),
            scenario: PathBuf::new(),
            law: law.to_string(),
            plant: None,
            optimiser: Optimiser::Cmaes,
            evaluations,
            seed,
            within_effort: false,
            gain: Vec::new(),
            gains: Some("every".into()),
            spread: Some(spread),
            objective,
            case: cases,
        };
        Self::build(path, file, scenario)
    }

    /// Checks a parsed tune file against its loaded scenario.
    fn build(path: &Path, file: TuneFile, scenario: Scenario) -> Result<Self, StudyError> {
        let mut file = file;
        let registry = Registry::builtin();
        if !registry.contains(&file.law) {
            return Err(invalid(
                path,
                "law",
                format!("\"{}\"", file.law),
                format!("one of {}", registry.names().join(", ")),
            ));
        }
        let n = scenario.model.dof();
        let start = match scenario.controllers.iter().find(|c| c.name() == file.law) {
            Some(config) => config.clone(),
            None => {
                let spec = match crate::starter::model_gains(&scenario, registry, &file.law)? {
                    Some((spec, _)) => spec,
                    None => registry
                        .default_spec(&file.law)
                        .map_err(|e| invalid(path, "law", file.law.clone(), e.to_string()))?,
                };
                spec.check(n)
                    .map_err(|e| invalid(path, "law", file.law.clone(), e.to_string()))?
            }
        };
        let plant = match &file.plant {
            None => PlantKind::Analytic,
            Some(name) => PlantKind::from_name(name)
                .ok_or_else(|| invalid(path, "plant", format!("\"{name}\""), PlantKind::names()))?,
        };
        let table = law_table(&start)?;
        match (file.gains.as_deref(), file.gain.is_empty()) {
            (None, true) => {
                return Err(invalid(
                    path,
                    "gain",
                    "(none)".into(),
                    "at least one [[gain]], or gains = \"every\"".into(),
                ));
            }
            (Some(_), false) => {
                return Err(invalid(
                    path,
                    "gains",
                    "with [[gain]] tables".into(),
                    "either gains = \"every\" or [[gain]] tables, not both".into(),
                ));
            }
            (Some("every"), true) => {
                let spread = file.spread.unwrap_or(DEFAULT_SPREAD);
                if !(spread.is_finite() && spread > 1.0) {
                    return Err(invalid(
                        path,
                        "spread",
                        spread.to_string(),
                        "a factor > 1".into(),
                    ));
                }
                file.gain = every_gain(&table, n, spread);
                if file.gain.is_empty() {
                    return Err(invalid(
                        path,
                        "gains",
                        "\"every\"".into(),
                        format!("a law with per-joint gains; `{}` has none", file.law),
                    ));
                }
            }
            (Some(other), true) => {
                return Err(invalid(
                    path,
                    "gains",
                    format!("\"{other}\""),
                    "\"every\"".into(),
                ));
            }
            (None, false) => {
                if file.spread.is_some() {
                    return Err(invalid(
                        path,
                        "spread",
                        "with [[gain]] tables".into(),
                        "spread only with gains = \"every\"".into(),
                    ));
                }
            }
        }
        for (k, g) in file.gain.iter().enumerate() {
            let key = format!("gain[{k}]");
            if !table.contains_key(&g.key) {
                let names: Vec<&str> = table.keys().map(String::as_str).collect();
                return Err(invalid(
                    path,
                    &format!("{key}.key"),
                    format!("\"{}\"", g.key),
                    format!("a gain of `{}`: {}", file.law, names.join(", ")),
                ));
            }
            let box_ok = g.low.is_finite()
                && g.high.is_finite()
                && g.low < g.high
                && (!g.log || g.low > 0.0)
                && (!g.relative || g.low >= 0.0);
            if !box_ok {
                return Err(invalid(
                    path,
                    &key,
                    format!("low = {}, high = {}", g.low, g.high),
                    "finite low < high, low > 0 with log = true, low >= 0 with relative = true"
                        .into(),
                ));
            }
            if g.relative && !table.get(&g.key).is_some_and(toml::Value::is_array) {
                return Err(invalid(
                    path,
                    &format!("{key}.relative"),
                    "true".into(),
                    format!(
                        "a per-joint gain; `{}` of `{}` is one of the law's constants",
                        g.key, file.law
                    ),
                ));
            }
            if file.gain[..k].iter().any(|h| h.key == g.key) {
                return Err(invalid(
                    path,
                    &format!("{key}.key"),
                    format!("\"{}\"", g.key),
                    "each gain tuned once".into(),
                ));
            }
        }
        if file.evaluations == 0 || file.evaluations > 1_000_000 {
            return Err(invalid(
                path,
                "evaluations",
                file.evaluations.to_string(),
                "1 to 1000000".into(),
            ));
        }
        let weights = [
            file.objective.rmse,
            file.objective.max_e_after,
            file.objective.rms_tau,
            file.objective.tv_tau,
            file.objective.peak_over_effort,
        ];
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
            || weights.iter().all(|w| *w == 0.0)
        {
            return Err(invalid(
                path,
                "objective",
                format!("{weights:?}"),
                "finite weights >= 0, at least one > 0".into(),
            ));
        }
        let labels = [file.law.clone()];
        let mut cases = Vec::new();
        for (c, table) in file.case.iter().enumerate() {
            let mut settings = Vec::new();
            for (key, value) in table {
                let at = format!("case[{c}].{key}");
                let setting = Setting::parse(key, &labels)
                    .map_err(|e| invalid(path, &at, String::new(), e))?;
                if matches!(setting, Setting::Gain { .. }) {
                    return Err(invalid(
                        path,
                        &at,
                        key.clone(),
                        "a case setting, not a gain (tuned gains are [[gain]])".into(),
                    ));
                }
                let number = number(value)
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| invalid(path, &at, value.to_string(), "a number".into()))?;
                settings.push((key.clone(), number));
            }
            cases.push(settings);
        }
        if cases.is_empty() {
            cases.push(Vec::new());
        }
        Ok(Self {
            path: path.to_path_buf(),
            name: file.name,
            description: file.description,
            scenario,
            start,
            plant,
            gains: file.gain,
            objective: file.objective,
            cases,
            optimiser: file.optimiser,
            evaluations: file.evaluations,
            seed: file.seed,
            within_effort: file.within_effort,
        })
    }

    /// The search space's dimension: one coordinate per shared gain, one per joint for a
    /// per-joint gain.
    pub fn dimension(&self) -> usize {
        let n = self.scenario.model.dof();
        self.gains
            .iter()
            .map(|g| if g.per_joint { n } else { 1 })
            .sum()
    }

    /// The gains at the point `x` of [0, 1]^d (clamped to it), or why the law refuses them,
    /// and each coordinate's value (a gain, or a relative gain's factor).
    fn config_at(&self, x: &[f64]) -> Result<(Result<LawConfig, String>, Vec<f64>), StudyError> {
        let n = self.scenario.model.dof();
        let start = law_table(&self.start)?;
        let mut table = start.clone();
        let mut values = Vec::with_capacity(x.len());
        let mut k = 0;
        for g in &self.gains {
            let map = |u: f64| {
                let u = u.clamp(0.0, 1.0);
                if g.log {
                    (g.low.ln() + u * (g.high.ln() - g.low.ln())).exp()
                } else {
                    g.low + u * (g.high - g.low)
                }
            };
            let coordinates: Vec<f64> = if g.per_joint {
                x[k..k + n].iter().map(|u| map(*u)).collect()
            } else {
                vec![map(x[k])]
            };
            k += coordinates.len();
            values.extend(&coordinates);
            let value = if g.relative {
                let base = per_joint(start.get(&g.key), n);
                let factor = |i: usize| coordinates[if g.per_joint { i } else { 0 }];
                toml::Value::Array(
                    (0..n)
                        .map(|i| toml::Value::Float(base[i] * factor(i)))
                        .collect(),
                )
            } else if g.per_joint {
                toml::Value::Array(coordinates.iter().map(|v| toml::Value::Float(*v)).collect())
            } else {
                toml::Value::Float(coordinates[0])
            };
            table.insert(g.key.clone(), value);
        }
        let config = self
            .start
            .respec(toml::Value::Table(table))
            .map_err(|e| e.to_string())
            .and_then(|spec| spec.check(n).map_err(|e| e.to_string()));
        Ok((config, values))
    }

    /// The start's place in [0, 1]^d (each tuned gain's mean over the joints for a shared
    /// coordinate), clamped to the box.
    fn start_point(&self) -> Result<Vec<f64>, StudyError> {
        let n = self.scenario.model.dof();
        let table = law_table(&self.start)?;
        let mut x = Vec::new();
        for g in &self.gains {
            let per = if g.relative {
                vec![1.0; n]
            } else {
                per_joint(table.get(&g.key), n)
            };
            let unit = |v: f64| {
                let u = if g.log {
                    (v.max(f64::MIN_POSITIVE).ln() - g.low.ln()) / (g.high.ln() - g.low.ln())
                } else {
                    (v - g.low) / (g.high - g.low)
                };
                if u.is_finite() {
                    u.clamp(0.0, 1.0)
                } else {
                    0.5
                }
            };
            if g.per_joint {
                x.extend(per.iter().map(|v| unit(*v)));
            } else {
                x.push(unit(per.iter().sum::<f64>() / n.max(1) as f64));
            }
        }
        Ok(x)
    }
}

/// A table entry's value on each of `n` joints (NaN where it has none).
fn per_joint(value: Option<&toml::Value>, n: usize) -> Vec<f64> {
    match value {
        Some(toml::Value::Array(a)) if a.len() == n => {
            a.iter().map(|v| number(v).unwrap_or(f64::NAN)).collect()
        }
        Some(v) => vec![number(v).unwrap_or(f64::NAN); n],
        None => vec![f64::NAN; n],
    }
}

/// `gains = "every"`: each per-joint gain of the law's checked table (an array of `n` numbers,
/// not all zero; plain numbers are the law's structural constants, exponents and the like, and
/// stay) as one shared factor on its start, log-scaled over [1/spread, spread].
fn every_gain(table: &toml::Table, n: usize, spread: f64) -> Vec<TunedGain> {
    table
        .iter()
        .filter(|(_, v)| {
            v.as_array().is_some_and(|a| {
                a.len() == n
                    && a.iter().all(|x| number(x).is_some())
                    && a.iter().any(|x| number(x).is_some_and(|x| x != 0.0))
            })
        })
        .map(|(key, _)| TunedGain {
            key: key.clone(),
            low: 1.0 / spread,
            high: spread,
            log: true,
            per_joint: false,
            relative: true,
        })
        .collect()
}

/// The law's gains as its scenario table, without the `law` key.
fn law_table(config: &LawConfig) -> Result<toml::Table, StudyError> {
    gains_table(config).ok_or_else(|| {
        StudyError::Tune(format!(
            "the gains of `{}` cannot be written as a table",
            config.name()
        ))
    })
}

/// `config` as a scenario file's `[[controllers]]` table, ready to paste.
pub fn controllers_table(config: &LawConfig) -> Result<String, StudyError> {
    let body = toml::to_string(config)
        .map_err(|e| StudyError::Tune(format!("cannot write the gains: {e}")))?;
    Ok(format!("[[controllers]]\n{body}"))
}

/// The best gains a tune wrote to `dir` (`dir/best.toml`, one `[[controllers]]` table),
/// checked for `dof` joints.
pub fn load_best(dir: &Path, dof: usize) -> Result<LawConfig, StudyError> {
    let path = dir.join("best.toml");
    let text = std::fs::read_to_string(&path).map_err(|source| ScenarioError::Read {
        path: path.clone(),
        source,
    })?;
    let file: toml::Table = toml::from_str(&text).map_err(|e| {
        invalid(
            &path,
            "",
            e.message().to_string(),
            "a tune's best.toml".into(),
        )
    })?;
    let table = match file.get("controllers") {
        Some(toml::Value::Array(tables)) if tables.len() == 1 => tables[0].as_table(),
        _ => None,
    }
    .ok_or_else(|| {
        invalid(
            &path,
            "controllers",
            "(not one table)".into(),
            "one [[controllers]] table".into(),
        )
    })?;
    let spec = crate::scenario::law_spec(Registry::builtin(), table)
        .map_err(|(key, value, expected)| invalid(&path, &key, value, expected))?;
    spec.check(dof).map_err(|e| {
        invalid(
            &path,
            "controllers",
            e.to_string(),
            format!("gains for {dof} joints"),
        )
    })
}

/// What a tune found.
#[derive(Clone, Debug)]
pub struct TuneResult {
    /// The starting gains' run in every case (outside the budget; its `values` are the start's
    /// coordinates clamped to the box): the baseline the tune improves on.
    pub start: Evaluation,
    /// Every evaluation, in order.
    pub evaluations: Vec<Evaluation>,
    /// The index of the best (lowest objective; the first of equals).
    pub best: Option<usize>,
    /// Whether the budget was cut short by an interrupt.
    pub interrupted: bool,
}

/// Runs the tune: generations of candidates (CMA-ES's population, or up to 16 random points),
/// each candidate in every case through [`run_sweep`], until the budget is spent or
/// `interrupt` is set (the generation under way is dropped). `progress(done, budget, best)`
/// is called after each generation.
///
/// `previous` are a cut-short tune's evaluations (from [`read_evaluations`]): each whole
/// generation of them is replayed (the optimiser drawn and told as before, nothing run), after
/// checking that every recorded candidate is the one drawn now and that its rows give its
/// recorded objective; a generation recorded in part is run again.
pub fn run_tune(
    tune: &Tune,
    options: &SweepOptions,
    previous: &[Evaluation],
    interrupt: &AtomicBool,
    progress: &(dyn Fn(usize, usize, f64) + Sync),
) -> Result<TuneResult, StudyError> {
    let d = tune.dimension();
    let mut cmaes = match tune.optimiser {
        Optimiser::Cmaes => Some(
            Cmaes::new(&tune.start_point()?, 0.3, tune.seed)
                .map_err(|e| StudyError::Tune(e.to_string()))?,
        ),
        Optimiser::Random => None,
    };
    let mut random = control::random::splitmix64(tune.seed);
    let mut evaluations: Vec<Evaluation> = Vec::new();
    let mut interrupted = false;
    let mut generation = 0;
    // The starting gains, run once outside the budget: what the tune is measured against.
    let start = {
        let (_, values) = tune.config_at(&tune.start_point()?)?;
        let candidate = [(Ok(tune.start.clone()), values)];
        let mut rows = run_cases(tune, &candidate, options, interrupt)?;
        let rows = rows.pop().unwrap_or_default();
        let (objective, feasible) = objective(tune, &rows);
        let [(config, values)] = candidate;
        Evaluation {
            index: 0,
            generation: 0,
            config: config.ok(),
            values,
            objective,
            feasible,
            rows,
        }
    };
    if interrupt.load(std::sync::atomic::Ordering::SeqCst) {
        return Ok(TuneResult {
            start,
            evaluations,
            best: None,
            interrupted: true,
        });
    }
    while evaluations.len() < tune.evaluations {
        let left = tune.evaluations - evaluations.len();
        let points: Vec<Vec<f64>> = match &mut cmaes {
            Some(es) => es.ask(),
            None => (0..left.min(16))
                .map(|_| {
                    (0..d)
                        .map(|_| {
                            random = random.wrapping_add(control::random::GAMMA);
                            (control::random::mix64(random) >> 11) as f64 / (1u64 << 53) as f64
                        })
                        .collect()
                })
                .collect(),
        };
        let mut candidates = Vec::with_capacity(points.len());
        for x in &points {
            candidates.push(tune.config_at(x)?);
        }
        let recorded: Vec<&Evaluation> = previous
            .iter()
            .filter(|e| e.generation == generation)
            .collect();
        let mut values = Vec::with_capacity(points.len());
        if !recorded.is_empty() && recorded.len() == points.len() {
            // Replay: the recorded candidates, checked against the ones drawn.
            for (k, e) in recorded.into_iter().enumerate() {
                let (objective, _) = objective(tune, &e.rows);
                let objective = objective + penalty(&points[k]);
                let same = e.index == evaluations.len()
                    && e.values.len() == candidates[k].1.len()
                    && e.values
                        .iter()
                        .zip(&candidates[k].1)
                        .all(|(a, b)| a.to_bits() == b.to_bits())
                    && objective.to_bits() == e.objective.to_bits();
                if !same {
                    return Err(StudyError::Tune(format!(
                        "evaluation {} recorded is not the candidate this tune file and seed draw                          (gains, objective or cases differ): these are another tune's evaluations",
                        e.index
                    )));
                }
                values.push(e.objective);
                evaluations.push(Evaluation {
                    config: candidates[k].0.clone().ok(),
                    ..e.clone()
                });
            }
        } else {
            let rows = run_cases(tune, &candidates, options, interrupt)?;
            if interrupt.load(std::sync::atomic::Ordering::SeqCst) {
                interrupted = true;
                break;
            }
            for (k, ((config, coordinates), rows)) in candidates.into_iter().zip(rows).enumerate() {
                let (objective, feasible) = objective(tune, &rows);
                let objective = objective + penalty(&points[k]);
                values.push(objective);
                // CMA-ES's generation may overrun the budget: the extra candidates are run (a
                // generation is told whole) but only the budget's are kept.
                if evaluations.len() < tune.evaluations {
                    evaluations.push(Evaluation {
                        index: evaluations.len(),
                        generation,
                        config: config.ok(),
                        values: coordinates,
                        objective,
                        feasible,
                        rows,
                    });
                }
            }
        }
        if let Some(es) = &mut cmaes {
            es.tell(&values)
                .map_err(|e| StudyError::Tune(e.to_string()))?;
        }
        generation += 1;
        let best = evaluations
            .iter()
            .map(|e| e.objective)
            .fold(f64::INFINITY, f64::min);
        progress(evaluations.len(), tune.evaluations, best);
    }
    let best = evaluations
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.objective.total_cmp(&b.1.objective).then(a.0.cmp(&b.0)))
        .map(|(k, _)| k);
    Ok(TuneResult {
        start,
        evaluations,
        best,
        interrupted,
    })
}

/// A candidate outside [0, 1]^d pays 1e3 times its squared distance to it (it is run at the
/// nearest point), so that CMA-ES is pulled back inside.
fn penalty(x: &[f64]) -> f64 {
    1e3 * x
        .iter()
        .map(|u| (u - u.clamp(0.0, 1.0)).powi(2))
        .sum::<f64>()
}

/// Every candidate in every case: one sweep per case, the valid candidates as its
/// controllers; `rows[k]` are candidate k's rows, one per case, each with the case's number
/// and values and the law's name (an invalid candidate's rows say why it is).
fn run_cases(
    tune: &Tune,
    candidates: &[(Result<LawConfig, String>, Vec<f64>)],
    options: &SweepOptions,
    interrupt: &AtomicBool,
) -> Result<Vec<Vec<SweepRow>>, StudyError> {
    let laws: Vec<(String, LawConfig)> = candidates
        .iter()
        .enumerate()
        .filter_map(|(k, (config, _))| Some((format!("candidate{k}"), config.clone().ok()?)))
        .collect();
    let labels: Vec<String> = laws.iter().map(|(l, _)| l.clone()).collect();
    let name = tune.start.name();
    let mut out = vec![Vec::with_capacity(tune.cases.len()); candidates.len()];
    for (c, settings) in tune.cases.iter().enumerate() {
        let values: Vec<f64> = settings.iter().map(|(_, v)| *v).collect();
        let mut axes = Vec::with_capacity(settings.len());
        for (key, value) in settings {
            let setting =
                Setting::parse(key, &labels).map_err(|e| StudyError::Tune(e.to_string()))?;
            axes.push(Axis {
                key: key.clone(),
                setting,
                values: AxisValues::Grid(vec![*value]),
            });
        }
        let mut rows = if laws.is_empty() {
            Vec::new()
        } else {
            let sweep = Sweep {
                path: tune.path.clone(),
                name: tune.name.clone(),
                description: tune.description.clone(),
                scenario: tune.scenario.clone(),
                plant: tune.plant,
                laws: laws.clone(),
                seed: tune.seed,
                samples: 1,
                axes,
            };
            run_sweep(&sweep, options, interrupt, &|_, _, _| {})?
        }
        .into_iter();
        if interrupt.load(std::sync::atomic::Ordering::SeqCst) {
            // The sweep stopped taking runs: this generation is dropped whole.
            return Ok(out);
        }
        for (k, (config, _)) in candidates.iter().enumerate() {
            let mut row = match config {
                Ok(_) => rows.next().ok_or_else(|| {
                    StudyError::Tune(format!("case {c}: the sweep returned too few rows"))
                })?,
                Err(reason) => invalid_row(&tune.scenario.model, reason.clone()),
            };
            row.case = c;
            row.controller = name.to_string();
            row.values = values.clone();
            out[k].push(row);
        }
    }
    Ok(out)
}

/// The objective of one candidate's rows (one per case) and whether every case held: the
/// mean of [`Objective::score`] over the cases.
fn objective(tune: &Tune, rows: &[SweepRow]) -> (f64, bool) {
    let effort = efforts(&tune.scenario.model);
    let mut total = 0.0;
    let mut feasible = rows.len() == tune.cases.len();
    for (c, row) in rows.iter().enumerate() {
        let duration = tune.cases.get(c).and_then(|settings| {
            settings
                .iter()
                .find(|(key, _)| key == "simulation.duration")
                .map(|(_, v)| *v)
        });
        let duration = duration.unwrap_or(tune.scenario.config.duration);
        let (score, held) = tune
            .objective
            .score(row, &effort, duration, tune.within_effort);
        total += score;
        feasible &= held;
    }
    (total / rows.len().max(1) as f64, feasible)
}

/// Each joint's URDF effort rating (0 where it has none).
pub fn efforts(model: &dynamics::Model) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| j.limits.effort)
        .map(|e| if e.is_finite() && e > 0.0 { e } else { 0.0 })
        .collect()
}

/// The largest peak |torque| over the joint's rating (joints without one left out).
pub fn peak_over_effort(row: &SweepRow, effort: &[f64]) -> f64 {
    row.max_tau
        .iter()
        .zip(effort)
        .map(|(t, e)| if *e > 0.0 { t / e } else { 0.0 })
        .fold(0.0f64, f64::max)
}

impl Objective {
    /// One run's score (lower is better) and whether it held: the weighted metrics, the
    /// position errors over the headline joints ([`crate::sweep::headline_kind`]: the revolute
    /// ones in deg, else the prismatic ones in mm, never a sum of the two units), the torques
    /// averaged over every joint. A run that did not complete (or, with `within_effort`, went
    /// beyond a rating) scores 1e6 (1 + the share of its `duration` it missed), 1.5e6 beyond
    /// the effort, so that every run that held beats every one that did not.
    pub fn score(
        &self,
        row: &SweepRow,
        effort: &[f64],
        duration: f64,
        within_effort: bool,
    ) -> (f64, bool) {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let peak = peak_over_effort(row, effort);
        let complete = row.status == "complete";
        let held = complete && (!within_effort || peak <= 1.0);
        if !held {
            let lived = row.stop_t.map_or(0.0, |t| (t / duration).clamp(0.0, 1.0));
            let missed = if complete { 0.5 } else { 1.0 - lived };
            return (1e6 * (1.0 + missed), false);
        }
        let value = self.rmse * row.rmse_mean()
            + self.max_e_after * row.max_e_after_max()
            + self.rms_tau * mean(&row.rms_tau)
            + self.tv_tau * mean(&row.tv_tau)
            + self.peak_over_effort * peak;
        (if value.is_finite() { value } else { 2e6 }, true)
    }
}
