//! Parameter sweeps and Monte Carlo studies: a base scenario, grid axes and random axes over
//! scalar settings ([`Setting`]), every case x controller run on all cores, one result row each.
//!
//! Cases are numbered: case c is grid point c / samples (the last grid axis varying fastest)
//! with random draw c % samples, and every random value is a pure function of (seed, case,
//! axis), so any case, and any shard of the cases, reproduces on its own. Results do not depend
//! on the thread count: each run is independent and deterministic.

pub(crate) mod arrow_table;
mod batching;
mod file;
mod fingerprint;
pub(crate) mod setting;
pub(crate) mod spread;
pub(crate) mod table;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use control::{AnalyticBatch, BATCH_LANES, BatchRun, LawConfig, simulate, simulate_batch};

use crate::error::{ScenarioError, StudyError};
use crate::plant_kind::PlantKind;
use crate::runner::controller_labels;
use crate::scenario::Scenario;
use crate::work::WorkEstimate;
pub use arrow_table::rows_arrow;
use batching::{Batching, GroupKey};
pub use fingerprint::RESULTS_VERSION;
pub use setting::{SETTING_KEYS, Setting};
pub use table::{
    SweepRow, header_line, headline_kind, merge_rows, read_rows, row_line, rows_csv, summary_json,
    whole_lines,
};

/// How an axis draws its values.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValues {
    /// The grid's values.
    Grid(Vec<f64>),
    /// Uniform on [low, high].
    Uniform(f64, f64),
    /// Normal with mean and standard deviation.
    Normal(f64, f64),
}

/// One axis of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The key, as the sweep file writes it.
    pub key: String,
    /// What it changes.
    pub setting: Setting,
    /// Its values.
    pub values: AxisValues,
}

/// A loaded, checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub path: PathBuf,
    /// The `name` key.
    pub name: String,
    /// The `description` key.
    pub description: String,
    /// The base scenario.
    pub scenario: Scenario,
    /// The plant every case runs on.
    pub plant: PlantKind,
    /// The controllers, by label.
    pub laws: Vec<(String, LawConfig)>,
    /// The seed of the random draws.
    pub seed: u64,
    /// Random draws per grid point.
    pub samples: usize,
    /// The grid axes, then the random axes.
    pub axes: Vec<Axis>,
}

/// One case: its index and every axis's value.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The case number.
    pub index: usize,
    /// One value per axis, in the sweep's order.
    pub values: Vec<f64>,
}

/// The most cases a sweep may have.
pub const MAX_CASES: usize = 10_000_000;

impl Sweep {
    /// Loads and checks a sweep file (and its scenario, whose laws are the built-in ones).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        Self::load_with(path, control::Registry::builtin())
    }

    /// [`Sweep::load`] with a scenario whose laws are those of `registry`.
    pub fn load_with(
        path: impl AsRef<Path>,
        registry: &control::Registry,
    ) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_with(&text, path, registry)
    }

    /// Parses sweep text; `path` names it in errors and anchors the scenario's path.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, StudyError> {
        Self::from_toml_with(text, path, control::Registry::builtin())
    }

    /// [`Sweep::from_toml`] with a scenario whose laws are those of `registry`.
    pub fn from_toml_with(
        text: &str,
        path: &Path,
        registry: &control::Registry,
    ) -> Result<Self, StudyError> {
        let file: file::SweepFile =
            toml::from_str(text).map_err(|source| ScenarioError::Parse {
                path: path.to_path_buf(),
                source,
            })?;
        let invalid = |key: &str, value: String, expected: String| -> StudyError {
            ScenarioError::Invalid {
                path: path.to_path_buf(),
                line: None,
                key: key.to_string(),
                value,
                expected,
            }
            .into()
        };
        // The name becomes the default output folder `sweep_<name>`: one plain path component,
        // so that a sweep file never writes outside the current folder.
        let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
        if file.name.is_empty()
            || file.name.len() > 100
            || !file.name.chars().all(plain)
            || file.name.chars().all(|c| c == '.')
        {
            return Err(invalid(
                "name",
                format!("{:?}", file.name),
                "1 to 100 letters, digits, `_`, `-` or `.` (the default output folder is sweep_<name>)".into(),
            ));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let scenario = Scenario::load_with(base.join(&file.scenario), registry)?;
        let plant = match file.plant.as_deref() {
            None => PlantKind::Analytic,
            Some(name) => PlantKind::from_name(name).ok_or_else(|| {
                invalid(
                    "plant",
                    name.to_string(),
                    format!("one of {}", PlantKind::names()),
                )
            })?,
        };
        let labels = controller_labels(&scenario.controllers);
        let all: Vec<(String, LawConfig)> = labels
            .into_iter()
            .zip(scenario.controllers.iter().cloned())
            .collect();
        let laws = match &file.controllers {
            None => all,
            Some(names) => {
                let mut chosen = Vec::new();
                for (i, name) in names.iter().enumerate() {
                    if names[..i].contains(name) {
                        return Err(invalid(
                            "controllers",
                            name.clone(),
                            "each label once (it is listed twice)".into(),
                        ));
                    }
                    match all.iter().find(|(l, _)| l == name) {
                        Some(law) => chosen.push(law.clone()),
                        None => {
                            return Err(invalid(
                                "controllers",
                                name.clone(),
                                format!(
                                    "a controller label of the scenario ({})",
                                    all.iter()
                                        .map(|(l, _)| l.as_str())
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                ),
                            ));
                        }
                    }
                }
                chosen
            }
        };
        if laws.is_empty() {
            return Err(invalid("controllers", "[]".into(), "at least one".into()));
        }
        let labels: Vec<String> = laws.iter().map(|(l, _)| l.clone()).collect();
        let mut axes = Vec::new();
        for (i, g) in file.grid.iter().enumerate() {
            let key = format!("grid[{i}]");
            let setting = Setting::parse(&g.key, &labels)
                .map_err(|e| invalid(&format!("{key}.key"), g.key.clone(), e))?;
            // Checked before the values are built: a count of 10^9 would allocate gigabytes
            // before the case limit below refused it.
            if let Some(count) = g.count.filter(|&c| c > MAX_CASES) {
                return Err(invalid(
                    &format!("{key}.count"),
                    count.to_string(),
                    format!("at most {MAX_CASES} (the most cases a sweep runs)"),
                ));
            }
            let values = match (&g.values, g.from, g.to, g.count) {
                (Some(v), None, None, None) if !v.is_empty() => v.clone(),
                (None, Some(from), Some(to), Some(count)) if count >= 1 => {
                    if g.log && !(from > 0.0 && to > 0.0) {
                        return Err(invalid(
                            &key,
                            format!("from = {from}, to = {to}"),
                            "from > 0 and to > 0 for a geometric range".into(),
                        ));
                    }
                    (0..count)
                        .map(|k| {
                            let f = if count == 1 {
                                0.0
                            } else {
                                k as f64 / (count - 1) as f64
                            };
                            if g.log {
                                from * (to / from).powf(f)
                            } else {
                                from + (to - from) * f
                            }
                        })
                        .collect()
                }
                _ => {
                    return Err(invalid(
                        &key,
                        format!("{:?}", g.values),
                        "either `values = [...]` (not empty) or `from`, `to` and `count >= 1`"
                            .into(),
                    ));
                }
            };
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(invalid(&key, v.to_string(), "finite values".into()));
            }
            axes.push(Axis {
                key: g.key.clone(),
                setting,
                values: AxisValues::Grid(values),
            });
        }
        for (i, r) in file.random.iter().enumerate() {
            let key = format!("random[{i}]");
            let setting = Setting::parse(&r.key, &labels)
                .map_err(|e| invalid(&format!("{key}.key"), r.key.clone(), e))?;
            let values = match (r.uniform, r.normal) {
                (Some([lo, hi]), None) if lo.is_finite() && hi.is_finite() && lo <= hi => {
                    AxisValues::Uniform(lo, hi)
                }
                (None, Some([mean, std])) if mean.is_finite() && std.is_finite() && std >= 0.0 => {
                    AxisValues::Normal(mean, std)
                }
                _ => {
                    return Err(invalid(
                        &key,
                        format!("uniform = {:?}, normal = {:?}", r.uniform, r.normal),
                        "either `uniform = [low, high]` (low <= high) or `normal = [mean, std]` (std >= 0)"
                            .into(),
                    ));
                }
            };
            axes.push(Axis {
                key: r.key.clone(),
                setting,
                values,
            });
        }
        // Two axes on one key would both set it, the later one winning: the first axis's
        // column in the results would then be false.
        for (i, axis) in axes.iter().enumerate() {
            if let Some(j) = axes[..i].iter().position(|a| a.key == axis.key) {
                return Err(invalid(
                    &format!("axis {} (`{}`)", i + 1, axis.key),
                    axis.key.clone(),
                    format!("a key no other axis sets (axis {} sets it)", j + 1),
                ));
            }
        }
        // A gain the law does not have is an error here, not in every case.
        for (i, axis) in axes.iter().enumerate() {
            if let Setting::Gain {
                controller, gain, ..
            } = &axis.setting
            {
                let n = scenario.model.dof();
                for (_, config) in laws.iter().filter(|(l, _)| l == controller) {
                    setting::with_gain(config, gain, true, 1.0, n).map_err(|e| {
                        invalid(
                            &format!("axis {} (`{}`)", i + 1, axis.key),
                            axis.key.clone(),
                            e,
                        )
                    })?;
                }
            }
        }
        let samples = file.samples.unwrap_or(1);
        if samples == 0 || samples > MAX_CASES {
            return Err(invalid(
                "samples",
                samples.to_string(),
                format!("at least 1 and at most {MAX_CASES}"),
            ));
        }
        let sweep = Self {
            path: path.to_path_buf(),
            name: file.name,
            description: file.description,
            scenario,
            plant,
            laws,
            seed: file.seed,
            samples,
            axes,
        };
        let cases = sweep.grid_points().saturating_mul(samples);
        if cases > MAX_CASES {
            return Err(invalid(
                "grid",
                format!("{cases} cases"),
                format!("at most {MAX_CASES} cases"),
            ));
        }
        Ok(sweep)
    }

    /// The number of grid points (1 without grid axes).
    pub fn grid_points(&self) -> usize {
        self.axes
            .iter()
            .map(|a| match &a.values {
                AxisValues::Grid(v) => v.len(),
                _ => 1,
            })
            .fold(1usize, usize::saturating_mul)
    }

    /// The number of cases.
    pub fn cases(&self) -> usize {
        self.grid_points() * self.samples
    }

    /// Case `index`: grid point index / samples (the last grid axis fastest), draw
    /// index % samples; each random value from (seed, index, axis) alone.
    pub fn case(&self, index: usize) -> Case {
        let mut point = index / self.samples;
        let mut values = vec![0.0; self.axes.len()];
        for (a, axis) in self.axes.iter().enumerate().rev() {
            if let AxisValues::Grid(v) = &axis.values {
                values[a] = v[point % v.len()];
                point /= v.len();
            }
        }
        for (a, axis) in self.axes.iter().enumerate() {
            let u = |k: u64| unit(self.seed, index as u64, a as u64, k);
            values[a] = match axis.values {
                AxisValues::Grid(_) => values[a],
                AxisValues::Uniform(lo, hi) => lo + (hi - lo) * u(0),
                // Box-Muller from two uniform draws in (0, 1].
                AxisValues::Normal(mean, std) => {
                    let (u1, u2) = (1.0 - u(0), u(1));
                    mean + std * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                }
            };
        }
        Case { index, values }
    }
}

/// A uniform number in [0, 1) from (seed, case, axis, k): SplitMix64 of their mix.
fn unit(seed: u64, case: u64, axis: u64, k: u64) -> f64 {
    let mut z = seed
        ^ case.wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ axis.wrapping_mul(0xbf58_476d_1ce4_e5b9)
        ^ k.wrapping_mul(0x94d0_49bb_1331_11eb);
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Which runs of a sweep to do, and how.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Worker threads (at least 1).
    pub threads: usize,
    /// Run only the cases c with c % shard.1 == shard.0 (0-based).
    pub shard: (usize, usize),
    /// (case, controller) pairs already done (from `--resume`): skipped.
    pub done: Vec<(usize, String)>,
    /// Confirms cases beyond the work estimate's limits.
    pub allow_long: bool,
    /// Runs advanced together in lock step on the analytic plant (1 to
    /// [`control::BATCH_LANES`]; 1: every run alone). Runs of the same plant structure, control
    /// period and RK4 step share a batch, `lanes` cases at a time, controller by controller
    /// (see `batching.rs`); each gives the same row as alone, bit for
    /// bit, so this changes only the speed (and the rows' wall time, which is the batch's
    /// shared equally between its runs). A sweep of fewer than `lanes` runs per thread
    /// batches them narrower, so that every thread has work.
    pub lanes: usize,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            shard: (0, 1),
            done: Vec::new(),
            allow_long: false,
            lanes: BATCH_LANES,
        }
    }
}

/// A sweep's runs as `options` selected them, planned without running anything: the (case,
/// controller) pairs, their work added up from every case's own settings, and the groups of
/// them that run in one batch. Made by [`plan`], run by [`run_plan`]; a caller that must act
/// between the check of the work and the first run (the sweep command makes its journal there)
/// plans once and runs the plan, instead of planning again in [`run_sweep`].
pub struct SweepPlan {
    jobs: Vec<(usize, usize)>,
    work: WorkEstimate,
    groups: Vec<Vec<usize>>,
}

impl SweepPlan {
    /// The work of the planned runs: what [`run_sweep`] checks against the limits (its
    /// `allow_long`) before it starts.
    pub fn work(&self) -> &WorkEstimate {
        &self.work
    }

    /// The number of batches (a run alone counts as one): the units the threads take in turn.
    pub fn batches(&self) -> usize {
        self.groups.len()
    }
}

/// The runs of `sweep` that `options` selects (its shard, less what is done), planned. A case
/// whose settings are absurd (beyond any limit on their own) is an error here.
pub fn plan(sweep: &Sweep, options: &SweepOptions) -> Result<SweepPlan, StudyError> {
    let (shard, shards) = options.shard;
    // A set, so that resuming costs O(jobs + done), not O(jobs x done).
    let done: std::collections::HashSet<(usize, &str)> = options
        .done
        .iter()
        .map(|(c, label)| (*c, label.as_str()))
        .collect();
    let jobs: Vec<(usize, usize)> = (0..sweep.cases())
        .filter(|c| c % shards.max(1) == shard)
        .flat_map(|c| (0..sweep.laws.len()).map(move |l| (c, l)))
        .filter(|&(c, l)| !done.contains(&(c, sweep.laws[l].0.as_str())))
        .collect();
    // The work of every selected run, added up and checked before anything runs.
    let mut total = WorkEstimate {
        runs: jobs.len(),
        control_samples: 0.0,
        substeps: 0.0,
        plant_steps: 0.0,
        joint_steps: 0.0,
        recorded_samples: 0.0,
        record_bytes: 0.0,
    };
    // (case, plant steps and joint steps of one run of it): the controllers of a case share
    // its settings.
    let mut last: Option<(usize, (f64, f64))> = None;
    // Groups of jobs that can run in one batch, built in the same pass. No wider than a share
    // of the jobs per thread: a small sweep (a tune's generation of 7 to 12 candidates) in one
    // batch would leave the other threads idle, and the rows are the same at any width.
    let per_thread = jobs.len().div_ceil(options.threads.max(1));
    let lanes = options.lanes.clamp(1, BATCH_LANES).min(per_thread.max(1));
    let mut batching = Batching::new(lanes);
    for (k, &(c, law)) in jobs.iter().enumerate() {
        if let Some((case, steps)) = last
            && case == c
        {
            total.plant_steps += steps.0;
            total.joint_steps += steps.1;
            batching.job(k, law);
            continue;
        }
        let (steps, key) = match sweep.setup(&sweep.case(c)) {
            Ok(setup) => {
                let one = WorkEstimate::new(
                    &setup.scenario.config,
                    sweep.plant,
                    &setup.scenario.plants,
                    setup.scenario.model.dof(),
                    1,
                );
                one.check(true)?;
                total.control_samples = total.control_samples.max(one.control_samples);
                total.substeps = total.substeps.max(one.substeps);
                (
                    (one.plant_steps, one.joint_steps),
                    GroupKey::of(sweep.plant, &setup, lanes),
                )
            }
            // A case whose settings cannot apply is a row saying so, at no cost.
            Err(_) => ((0.0, 0.0), None),
        };
        total.plant_steps += steps.0;
        total.joint_steps += steps.1;
        last = Some((c, steps));
        batching.case(key);
        batching.job(k, law);
    }
    Ok(SweepPlan {
        jobs,
        work: total,
        groups: batching.finish(),
    })
}

/// Runs the sweep's (case, controller) pairs that `options` selects on `options.threads`
/// threads, once their work is within the limits ([`plan`], then [`run_plan`]).
pub fn run_sweep(
    sweep: &Sweep,
    options: &SweepOptions,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(usize, usize, &[SweepRow]) + Sync),
) -> Result<Vec<SweepRow>, StudyError> {
    let planned = plan(sweep, options)?;
    planned.work().check(options.allow_long)?;
    Ok(run_plan(
        sweep,
        &planned,
        options.threads,
        interrupt,
        progress,
    ))
}

/// Runs the planned runs of `sweep` on `threads` threads, calling `progress(done, total, rows)`
/// with the rows of each run or batch as it ends (for a file written as the runs go, or a
/// progress display); stops taking new runs once `interrupt` is set (runs under way stop at
/// their next control sample and are not returned). The rows come sorted by case, then
/// controller order. The plan's work is not checked here: [`run_sweep`] checks it.
pub fn run_plan(
    sweep: &Sweep,
    plan: &SweepPlan,
    threads: usize,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(usize, usize, &[SweepRow]) + Sync),
) -> Vec<SweepRow> {
    let (jobs, groups) = (&plan.jobs, &plan.groups);
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let rows: Mutex<Vec<(usize, SweepRow)>> = Mutex::new(Vec::with_capacity(jobs.len()));
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                loop {
                    if interrupt.load(Ordering::Relaxed) {
                        return;
                    }
                    let g = next.fetch_add(1, Ordering::Relaxed);
                    let Some(group) = groups.get(g) else {
                        return;
                    };
                    let done: Vec<(usize, SweepRow)> = match group.as_slice() {
                        [k] => {
                            let (c, l) = jobs[*k];
                            vec![(*k, sweep.run_one(c, l, interrupt))]
                        }
                        ks => {
                            let pairs: Vec<(usize, usize)> = ks.iter().map(|&k| jobs[k]).collect();
                            ks.iter()
                                .copied()
                                .zip(sweep.run_batch(&pairs, interrupt))
                                .collect()
                        }
                    };
                    let interrupted = done.iter().any(|(_, r)| r.status == "interrupted");
                    let (ks, kept): (Vec<usize>, Vec<SweepRow>) = done
                        .into_iter()
                        .filter(|(_, r)| r.status != "interrupted")
                        .unzip();
                    let count = kept.len();
                    if count > 0 {
                        progress(
                            finished.fetch_add(count, Ordering::Relaxed) + count,
                            jobs.len(),
                            &kept,
                        );
                    }
                    if let Ok(mut rows) = rows.lock() {
                        rows.extend(ks.into_iter().zip(kept));
                    }
                    if interrupted {
                        return;
                    }
                }
            });
        }
    });
    let mut rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    rows.sort_by_key(|(k, _)| *k);
    rows.into_iter().map(|(_, r)| r).collect()
}

impl Sweep {
    fn setup(&self, case: &Case) -> Result<setting::CaseSetup, String> {
        let settings: Vec<Setting> = self.axes.iter().map(|a| a.setting.clone()).collect();
        let mut setup = setting::apply(
            &self.scenario,
            &self.laws,
            self.plant,
            &settings,
            &case.values,
            self.seed ^ (case.index as u64).wrapping_mul(0x2545_f491_4f6c_dd1d),
        )?;
        setup.scenario.config.record_metrics_only();
        Ok(setup)
    }

    /// Runs the (case, controller) pairs of one batch (their cases' plants share a
    /// [`GroupKey`]): a row for each, as [`Sweep::run_one`] would give it.
    fn run_batch(&self, pairs: &[(usize, usize)], interrupt: &AtomicBool) -> Vec<SweepRow> {
        let mut rows: Vec<SweepRow> = Vec::with_capacity(pairs.len());
        let mut setups = Vec::with_capacity(pairs.len());
        for &(index, law) in pairs {
            let case = self.case(index);
            rows.push(SweepRow::new(
                &case,
                &self.laws[law].0,
                &self.scenario.model,
            ));
            setups.push(self.setup(&case));
        }
        // Every run's setup and controller, or (if any cannot be built) every run alone, where
        // each says why.
        let alone = || -> Vec<SweepRow> {
            pairs
                .iter()
                .map(|&(c, l)| self.run_one(c, l, interrupt))
                .collect()
        };
        let Ok(ready) = setups
            .iter()
            .zip(pairs)
            .map(|(setup, &(_, law))| {
                let setup = setup.as_ref().map_err(|_| ())?;
                let controller = setup.laws[law]
                    .1
                    .build(&setup.controller_model)
                    .map_err(|_| ())?;
                Ok((setup, controller))
            })
            .collect::<Result<Vec<_>, ()>>()
        else {
            return alone();
        };
        let Some((first, _)) = ready.first() else {
            return Vec::new();
        };
        let config = &first.scenario.config;
        let step = self
            .plant
            .step(&first.scenario.plants)
            .min(config.control_period);
        let Ok(mut batch) = AnalyticBatch::new(&first.plant_model, step, pairs.len()) else {
            return alone();
        };
        // Each lane its own case's plant model.
        if ready
            .iter()
            .enumerate()
            .any(|(lane, (setup, _))| batch.set_model(lane, &setup.plant_model).is_err())
        {
            return alone();
        }
        let mut ready = ready;
        let mut runs: Vec<BatchRun> = ready
            .iter_mut()
            .map(|(setup, controller)| BatchRun {
                controller: controller.as_mut(),
                task: &setup.scenario.task,
                config: &setup.scenario.config,
            })
            .collect();
        match simulate_batch(&mut batch, &mut runs, interrupt) {
            Ok(results) if results.len() == rows.len() => rows
                .into_iter()
                .zip(results)
                .zip(&ready)
                .map(|((row, result), (setup, _))| match result {
                    Ok(run) => {
                        let wall = run.wall_s;
                        row.with_run(&run, &setup.plant_model, wall)
                    }
                    Err(e) => row.invalid(e.to_string()),
                })
                .collect(),
            _ => alone(),
        }
    }

    /// Runs controller `law` on case `index`: a row, whatever happened.
    fn run_one(&self, index: usize, law: usize, interrupt: &AtomicBool) -> SweepRow {
        let case = self.case(index);
        let label = self.laws[law].0.clone();
        let started = Instant::now();
        let row = SweepRow::new(&case, &label, &self.scenario.model);
        let setup = match self.setup(&case) {
            Ok(s) => s,
            Err(e) => return row.invalid(e),
        };
        let config = &setup.laws[law].1;
        let result = (|| -> Result<control::Run, String> {
            let mut controller = config
                .build(&setup.controller_model)
                .map_err(|e| e.to_string())?;
            let mut plant = self
                .plant
                .build(
                    &setup.plant_model,
                    &setup.scenario.plants,
                    setup.scenario.config.control_period,
                )
                .map_err(|e| e.to_string())?;
            simulate(
                plant.as_mut(),
                controller.as_mut(),
                &setup.scenario.task,
                &setup.scenario.config,
                interrupt,
            )
            .map_err(|e| e.to_string())
        })();
        match result {
            Ok(run) => row.with_run(&run, &setup.plant_model, started.elapsed().as_secs_f64()),
            Err(e) => row.invalid(e),
        }
    }
}
