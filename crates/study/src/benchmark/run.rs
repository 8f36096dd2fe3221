//! Running a benchmark: per robot, its nominal run (the starter scenario at the benchmark's rate
//! and duration), every law tuned on the tuning protocol (the laws' tunes side by side, one
//! thread each), then every protocol as one sweep of every law with its starter and its tuned
//! gains.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use control::{LawConfig, Registry};

use super::{Benchmark, Robot};
use crate::error::StudyError;
use crate::plant_kind::PlantKind;
use crate::scenario::Scenario;
use crate::starter::{StarterOptions, starter_scenario};
use crate::sweep::{Axis, AxisValues, Setting, Sweep, SweepOptions, SweepRow, run_sweep};
use crate::tune::{Tune, run_tune};

/// How a benchmark runs (none of it changes a number).
#[derive(Clone, Debug)]
pub struct BenchmarkOptions {
    /// Worker threads.
    pub threads: usize,
    /// Lanes of the batched analytic plant, 1 to 8.
    pub lanes: usize,
    /// Lift the sweep runner's work limit.
    pub allow_long: bool,
}

impl Default for BenchmarkOptions {
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            lanes: 8,
            allow_long: false,
        }
    }
}

/// One law's tune on one robot.
#[derive(Clone, Debug)]
pub struct TunedLaw {
    /// The robot.
    pub robot: String,
    /// The law.
    pub law: String,
    /// The starter gains' objective on the tuning protocol.
    pub start_objective: f64,
    /// The best objective found (the start's when no candidate beat it).
    pub objective: f64,
    /// Whether the best held on the tuning protocol.
    pub feasible: bool,
    /// The tuned gains: the best candidate's, or the starter's when no candidate beat them
    /// (`None` when neither is valid).
    pub config: Option<LawConfig>,
    /// Candidates evaluated.
    pub evaluations: usize,
    /// Wall time of the tune, s.
    pub wall_s: f64,
}

/// One protocol's runs on one robot: the sweep (its controllers labelled `starter/<law>` and
/// `tuned/<law>`) and its rows.
#[derive(Clone, Debug)]
pub struct Scored {
    /// The robot.
    pub robot: String,
    /// The protocol.
    pub protocol: String,
    /// The sweep that ran it.
    pub sweep: Sweep,
    /// Its rows, one per controller.
    pub rows: Vec<SweepRow>,
    /// Wall time, s.
    pub wall_s: f64,
}

/// What a benchmark found.
#[derive(Clone, Debug)]
pub struct BenchmarkResult {
    /// Each robot's degrees of freedom, in the benchmark's order.
    pub dof: Vec<(String, usize)>,
    /// Every law's tune on every robot.
    pub tuned: Vec<TunedLaw>,
    /// Every protocol on every robot.
    pub scored: Vec<Scored>,
    /// Whether an interrupt cut it short (what is here is whole: whole tunes, whole protocols).
    pub interrupted: bool,
}

/// The nominal run of `robot`: its starter scenario (reference inside its ranges and rated
/// speeds, every law with starter gains), at the benchmark's control rate and duration.
pub fn nominal_scenario(benchmark: &Benchmark, robot: &Robot) -> Result<Scenario, StudyError> {
    let options = StarterOptions {
        control_rate: benchmark.control_rate,
        duration: benchmark.duration,
        // The protocols fix the rate: the starter must not raise it for the switching laws.
        fixed_rate: true,
        ..StarterOptions::default()
    };
    let (mut scenario, _) = starter_scenario(&robot.urdf, &robot.lock, &options)?;
    scenario.name = robot.name.clone();
    Ok(scenario)
}

/// Runs `benchmark`; `progress(done, total, what)` after each tune and each protocol.
pub fn run_benchmark(
    benchmark: &Benchmark,
    options: &BenchmarkOptions,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(usize, usize, &str) + Sync),
) -> Result<BenchmarkResult, StudyError> {
    let laws = Registry::builtin().names();
    let total = benchmark.robots.len() * (laws.len() + benchmark.protocols.len());
    let done = AtomicUsize::new(0);
    let mut result = BenchmarkResult {
        dof: Vec::new(),
        tuned: Vec::new(),
        scored: Vec::new(),
        interrupted: false,
    };
    for robot in &benchmark.robots {
        let nominal = nominal_scenario(benchmark, robot)?;
        result.dof.push((robot.name.clone(), nominal.model.dof()));
        let tuned = tune_every_law(
            benchmark,
            robot,
            &nominal,
            &laws,
            options,
            interrupt,
            &|what| progress(done.fetch_add(1, Ordering::SeqCst) + 1, total, what),
        )?;
        if interrupt.load(Ordering::SeqCst) {
            result.interrupted = true;
            return Ok(result);
        }
        let mut controllers: Vec<(String, LawConfig)> = Vec::new();
        for law in &laws {
            if let Some(config) = nominal.controller(law) {
                controllers.push((format!("starter/{law}"), config.clone()));
            }
            if let Some(config) = tuned
                .iter()
                .find(|t| t.law == *law)
                .and_then(|t| t.config.clone())
            {
                controllers.push((format!("tuned/{law}"), config));
            }
        }
        result.tuned.extend(tuned);
        for protocol in &benchmark.protocols {
            let started = Instant::now();
            let labels: Vec<String> = controllers.iter().map(|(l, _)| l.clone()).collect();
            let mut axes = Vec::with_capacity(protocol.settings.len());
            for (key, value) in &protocol.settings {
                let setting = Setting::parse(key, &labels).map_err(StudyError::Benchmark)?;
                axes.push(Axis {
                    key: key.clone(),
                    setting,
                    values: AxisValues::Grid(vec![*value]),
                });
            }
            let sweep = Sweep {
                path: benchmark.path.clone(),
                name: format!("{}_{}", robot.name, protocol.name),
                description: protocol.description.clone(),
                scenario: nominal.clone(),
                plant: PlantKind::Analytic,
                laws: controllers.clone(),
                seed: benchmark.seed,
                samples: 1,
                axes,
            };
            let sweep_options = SweepOptions {
                threads: options.threads.max(1),
                lanes: options.lanes,
                allow_long: options.allow_long,
                ..SweepOptions::default()
            };
            let rows = run_sweep(&sweep, &sweep_options, interrupt, &|_, _, _| {})?;
            if interrupt.load(Ordering::SeqCst) {
                result.interrupted = true;
                return Ok(result);
            }
            result.scored.push(Scored {
                robot: robot.name.clone(),
                protocol: protocol.name.clone(),
                sweep,
                rows,
                wall_s: started.elapsed().as_secs_f64(),
            });
            progress(
                done.fetch_add(1, Ordering::SeqCst) + 1,
                total,
                &format!("{}: scored {}", robot.name, protocol.name),
            );
        }
    }
    Ok(result)
}

/// The tuning protocol's scenario: the nominal run moved to the tuning stretch.
fn tuning_scenario(benchmark: &Benchmark, nominal: &Scenario) -> Result<Scenario, StudyError> {
    let mut scenario = nominal.clone();
    scenario
        .set_start(benchmark.tuning.t0)
        .and_then(|()| scenario.set_duration(benchmark.tuning.duration))
        .map_err(|e| StudyError::Benchmark(format!("the tuning protocol: {e}")))?;
    Ok(scenario)
}

/// Every law tuned on `robot`, the tunes side by side (each on one thread, so that the
/// generations of several laws fill the cores), in the registry's order.
fn tune_every_law(
    benchmark: &Benchmark,
    robot: &Robot,
    nominal: &Scenario,
    laws: &[&'static str],
    options: &BenchmarkOptions,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<TunedLaw>, StudyError> {
    let scenario = tuning_scenario(benchmark, nominal)?;
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<Result<TunedLaw, StudyError>>>> =
        Mutex::new((0..laws.len()).map(|_| None).collect());
    let one = |law: &str| -> Result<TunedLaw, StudyError> {
        let started = Instant::now();
        let tune = Tune::every_gain(
            &benchmark.path,
            &format!("{}_{}_{law}", benchmark.name, robot.name),
            scenario.clone(),
            law,
            benchmark.score.clone(),
            Vec::new(),
            benchmark.tuning.evaluations,
            benchmark.seed,
            benchmark.tuning.spread,
        )?;
        let sweep_options = SweepOptions {
            threads: 1,
            lanes: options.lanes,
            allow_long: options.allow_long,
            ..SweepOptions::default()
        };
        let result = run_tune(&tune, &sweep_options, &[], interrupt, &|_, _, _| {})?;
        // The tuned gains are the best candidate, or the start when no candidate beat it.
        let best = result
            .best
            .map(|k| &result.evaluations[k])
            .filter(|b| b.objective < result.start.objective)
            .or(Some(&result.start));
        Ok(TunedLaw {
            robot: robot.name.clone(),
            law: law.to_string(),
            start_objective: result.start.objective,
            objective: best.map_or(f64::INFINITY, |b| b.objective),
            feasible: best.is_some_and(|b| b.feasible),
            config: best.and_then(|b| b.config.clone()),
            evaluations: result.evaluations.len(),
            wall_s: started.elapsed().as_secs_f64(),
        })
    };
    std::thread::scope(|scope| {
        for _ in 0..options.threads.clamp(1, laws.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= laws.len() || interrupt.load(Ordering::SeqCst) {
                        break;
                    }
                    let tuned = one(laws[k]);
                    let message = match &tuned {
                        Ok(t) => format!(
                            "{}: tuned {} ({:.4} -> {:.4})",
                            robot.name, t.law, t.start_objective, t.objective
                        ),
                        Err(e) => format!("{}: {}: {e}", robot.name, laws[k]),
                    };
                    if let Ok(mut slots) = out.lock() {
                        slots[k] = Some(tuned);
                    }
                    progress(&message);
                }
            });
        }
    });
    let slots = out
        .into_inner()
        .map_err(|_| StudyError::Benchmark("a tuning thread panicked".into()))?;
    let mut tuned = Vec::with_capacity(laws.len());
    for slot in slots {
        match slot {
            Some(Ok(t)) => tuned.push(t),
            Some(Err(e)) => return Err(e),
            // Left undone by an interrupt.
            None => {}
        }
    }
    Ok(tuned)
}
