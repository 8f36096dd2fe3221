//! `smc_arm.Scenario` (a scenario file, the paper's, or any URDF's starter), its runs with
//! registered laws and Python controllers, and `smc_arm.sweep`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use control::{LawConfig, Registry};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::toml_table;
use crate::error::{error, message, text};
use crate::model::Model;
use crate::python_controller::PythonController;
use crate::run::Run;
use crate::wait::detached;

/// A study: a model, a reference, a perturbation, an initial state, the run's settings and
/// its controllers.
///
/// Scenario.load(path), Scenario.paper() (the paper's study of the CRS A465) or
/// Scenario.starter(urdf) (a reference inside any URDF's ranges and rated speeds, every law
/// with gains chosen from its model); `run()` runs its controllers.
#[pyclass(name = "Scenario", module = "smc_arm")]
pub struct Scenario {
    inner: study::Scenario,
}

/// The paper's scenario file and its URDF, written once per process to a folder of its own so
/// that the scenario loads exactly as `paper_table` loads it.
fn paper_path() -> PyResult<PathBuf> {
    static PATH: std::sync::OnceLock<Result<PathBuf, String>> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("smc_arm_paper_{}", std::process::id()));
        let scenarios = dir.join("scenarios");
        let model = dir.join("crs_a465");
        let write = || -> std::io::Result<PathBuf> {
            std::fs::create_dir_all(&scenarios)?;
            std::fs::create_dir_all(&model)?;
            std::fs::write(model.join("crs_a465.urdf"), dynamics::sample::CRS_A465_URDF)?;
            let path = scenarios.join("paper.toml");
            std::fs::write(&path, PAPER_TOML)?;
            Ok(path)
        };
        write().map_err(|e| {
            format!(
                "cannot write the paper's scenario to {}: {e}",
                dir.display()
            )
        })
    })
    .clone()
    .map_err(message)
}

const PAPER_TOML: &str = include_str!("../../assets/scenarios/paper.toml");

/// One controller to run: a registered law with its gains, or a Python object.
enum Entry {
    Law(LawConfig),
    Python(String, Py<PyAny>),
}

impl Scenario {
    /// The law `name` as this scenario would run it: its own table, else the starter's rule
    /// for its model, else the law's defaults.
    fn law(&self, name: &str) -> PyResult<LawConfig> {
        if let Some(config) = self.inner.controller(name) {
            return Ok(config.clone());
        }
        let registry = Registry::builtin();
        if !registry.contains(name) {
            return Err(message(format!(
                "controller \"{name}\": expected one of {}, a law table (dict) or an object with a compute method",
                registry.names().join(", ")
            )));
        }
        let spec = match study::model_gains(&self.inner, registry, name).map_err(error)? {
            Some((spec, _)) => spec,
            None => registry.default_spec(name).map_err(error)?,
        };
        spec.check(self.inner.model.dof()).map_err(error)
    }

    fn entries(&self, controllers: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Entry>> {
        let Some(list) = controllers else {
            return Ok(self
                .inner
                .controllers
                .iter()
                .cloned()
                .map(Entry::Law)
                .collect());
        };
        let n = self.inner.model.dof();
        let mut out = Vec::new();
        for (k, item) in list.try_iter()?.enumerate() {
            let item = item?;
            if let Ok(name) = item.cast::<PyString>() {
                out.push(Entry::Law(self.law(&name.to_string())?));
            } else if let Ok(dict) = item.cast::<PyDict>() {
                let at = format!("controllers[{k}]");
                let table = toml_table(dict, "")?;
                let spec = study::scenario::law_spec(Registry::builtin(), &table).map_err(
                    |(key, value, expected)| {
                        message(format!("{at}.{key} = {value}: expected {expected}"))
                    },
                )?;
                out.push(Entry::Law(spec.check(n).map_err(error)?));
            } else if item.hasattr("compute")? {
                let name = match item.getattr("name") {
                    Ok(name) => name
                        .extract::<String>()
                        .map_err(|_| message(format!("controllers[{k}].name: expected a str")))?,
                    Err(_) => item.get_type().name()?.to_string(),
                };
                out.push(Entry::Python(name, item.unbind()));
            } else {
                return Err(message(format!(
                    "controllers[{k}] = {}: expected a law name, a law table (dict) or an object with a compute method",
                    item.repr()?
                )));
            }
        }
        Ok(out)
    }
}

/// Labels as the runner gives them ([`study::unique_labels`]).
fn labels(entries: &[Entry]) -> Vec<String> {
    study::unique_labels(entries.iter().map(|e| match e {
        Entry::Law(config) => config.name(),
        Entry::Python(name, _) => name.as_str(),
    }))
}

/// A closure that `Python::detach` runs on the calling thread: detach asks for `Send` because
/// other Python implementations may move it, which CPython's does not.
struct SameThread<F>(F);

// SAFETY: `Python::detach` calls its closure on the current thread before returning, so the
// closure (holding the run's plant, which is not `Send`) never crosses a thread.
unsafe impl<F> Send for SameThread<F> {}

impl<F> SameThread<F> {
    /// Calls the closure (taking the wrapper whole, so that a `move` closure captures it and
    /// not its field).
    fn call<T>(self) -> T
    where
        F: FnOnce() -> T,
    {
        (self.0)()
    }
}

/// What one run gave: the run, or why it could not start; and the exception a Python
/// controller raised.
type Outcome = (Result<control::Run, String>, Option<PyErr>);

fn run_one(
    scenario: &study::Scenario,
    plant: study::PlantKind,
    entry: &Entry,
    label: &str,
    interrupt: &AtomicBool,
) -> Outcome {
    let model = &scenario.model;
    let config = &scenario.config;
    let mut plant = match plant.build(model, &scenario.plants, config.control_period) {
        Ok(p) => p,
        Err(e) => return (Err(text(&e)), None),
    };
    match entry {
        Entry::Law(c) => match c.build(model) {
            Ok(mut law) => {
                let run = control::simulate(
                    plant.as_mut(),
                    law.as_mut(),
                    &scenario.task,
                    config,
                    interrupt,
                );
                (run.map_err(|e| text(&e)), None)
            }
            Err(e) => (Err(text(&e)), None),
        },
        Entry::Python(_, object) => {
            let object = Python::attach(|py| object.clone_ref(py));
            let mut python = PythonController::new(label.to_string(), object, model.dof());
            // Attached once and detached for the run, the thread keeps its Python thread state:
            // each sample's attach then only takes the GIL back.
            let work = SameThread(|| {
                control::simulate(
                    plant.as_mut(),
                    &mut python,
                    &scenario.task,
                    config,
                    interrupt,
                )
            });
            let run = Python::attach(|py| py.detach(move || work.call()));
            (run.map_err(|e| text(&e)), python.raised.take())
        }
    }
}

#[pymethods]
impl Scenario {
    /// Loads a scenario file (TOML, docs/scenarios.md).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: study::Scenario::load(&path).map_err(error)?,
        })
    }

    /// The paper's study: the CRS A465, its reference and perturbation, 20 kHz control, the
    /// paper's two laws with the paper's gains.
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        Self::load(paper_path()?)
    }

    /// The starter scenario of a URDF: a reference inside its ranges and rated speeds, every
    /// registered law with gains chosen from its model. `lock` holds joints at positions.
    #[staticmethod]
    #[pyo3(signature = (urdf, lock=None, control_rate=2000.0, duration=6.0))]
    fn starter(
        urdf: PathBuf,
        lock: Option<std::collections::BTreeMap<String, f64>>,
        control_rate: f64,
        duration: f64,
    ) -> PyResult<Self> {
        let lock: Vec<(String, f64)> = lock.unwrap_or_default().into_iter().collect();
        let options = study::StarterOptions {
            control_rate,
            duration,
            ..study::StarterOptions::default()
        };
        let (inner, _) = study::starter_scenario(&urdf, &lock, &options).map_err(error)?;
        Ok(Self { inner })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.model.dof()
    }

    /// The laws the scenario configures, in order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner
            .controllers
            .iter()
            .map(|c| c.name().to_string())
            .collect()
    }

    /// The run's duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.config.duration
    }

    /// The control rate, Hz.
    #[getter]
    fn control_rate(&self) -> f64 {
        1.0 / self.inner.config.control_period
    }

    /// Sets the duration, s.
    #[setter]
    fn set_duration(&mut self, value: f64) -> PyResult<()> {
        self.inner
            .set_duration(value)
            .map_err(|e| message(format!("duration = {value}: expected {}", e.expected)))
    }

    /// Sets the control rate, Hz.
    #[setter]
    fn set_control_rate(&mut self, value: f64) -> PyResult<()> {
        self.inner
            .set_control_rate(value)
            .map_err(|e| message(format!("control_rate = {value}: expected {}", e.expected)))
    }

    /// The scenario's model.
    #[getter]
    fn model(&self) -> Model {
        Model::new(self.inner.model.clone())
    }

    /// Runs controllers on a plant ("analytic", the RK4 model, or "rapier", the multibody),
    /// each on its own thread with the GIL released; returns one Run each, in order.
    ///
    /// `controllers`: None (the scenario's), or a list of law names (the scenario's gains for
    /// it, else the starter's rule), law tables (dicts as a scenario file's `[[controllers]]`)
    /// and Python objects with `compute(t, q, dq, q_ref, dq_ref, ddq_ref)` returning the torque
    /// and an optional `name`. A Python controller's exception, wrong length or non-finite
    /// torque raises smc_arm.Error naming it and the time (the exception as `__cause__`).
    #[pyo3(signature = (plant="analytic", controllers=None))]
    fn run(
        &self,
        py: Python<'_>,
        plant: &str,
        controllers: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<Run>> {
        let kind = study::PlantKind::from_name(plant).ok_or_else(|| {
            message(format!(
                "plant = \"{plant}\": expected {}",
                study::PlantKind::names()
            ))
        })?;
        let entries = self.entries(controllers)?;
        let labels = labels(&entries);
        let scenario = &self.inner;
        let outcomes: Vec<Outcome> = detached(py, |interrupt| {
            std::thread::scope(|scope| {
                let handles: Vec<_> = entries
                    .iter()
                    .zip(&labels)
                    .map(|(entry, label)| {
                        scope.spawn(move || run_one(scenario, kind, entry, label, interrupt))
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| {
                        h.join()
                            .unwrap_or_else(|_| (Err("the run panicked".into()), None))
                    })
                    .collect()
            })
        })?;
        let mut runs = Vec::with_capacity(outcomes.len());
        for ((outcome, raised), label) in outcomes.into_iter().zip(&labels) {
            let mut run = outcome.map_err(|e| message(format!("controller `{label}`: {e}")))?;
            if let Some(stop) = &run.stop
                && (raised.is_some()
                    || matches!(
                        stop,
                        control::SimulationError::Control(control::ControlError::External { .. })
                    ))
            {
                let err = message(text(stop));
                err.set_cause(py, raised);
                return Err(err);
            }
            run.controller = label.clone();
            runs.push(Run::of(run, &scenario.model));
        }
        Ok(runs)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, dof={}, controllers={:?})",
            self.inner.name,
            self.inner.model.dof(),
            self.controllers()
        )
    }
}

/// The registered laws' names.
#[pyfunction]
pub(crate) fn laws() -> Vec<&'static str> {
    Registry::builtin().names()
}

/// Runs a sweep file on every core (or `threads`), the GIL released, and returns its rows as a
/// pyarrow.Table (the `sweep` command's results.arrow). With `out`, also writes results.csv,
/// results.arrow and summary.json there, as the command does (the files must not exist).
#[pyfunction]
#[pyo3(signature = (path, out=None, threads=None))]
pub(crate) fn sweep(
    py: Python<'_>,
    path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
) -> PyResult<Py<PyAny>> {
    let sweep = study::sweep::Sweep::load(&path).map_err(error)?;
    let mut options = study::sweep::SweepOptions::default();
    if let Some(t) = threads {
        options.threads = t.max(1);
    }
    let rows = detached(py, |interrupt| {
        study::sweep::run_sweep(&sweep, &options, interrupt, &|_, _, _| {})
    })?
    .map_err(error)?;
    let bytes = study::sweep::rows_arrow(&sweep, &rows).map_err(error)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(&dir)
            .map_err(|e| message(format!("cannot create {}: {e}", dir.display())))?;
        let write = |name: &str, data: &[u8]| {
            let file = dir.join(name);
            study::atomic_file::write_new(&file, data)
                .map_err(|e| message(format!("cannot write {}: {e}", file.display())))
        };
        write(
            "results.csv",
            study::sweep::rows_csv(&sweep, &rows).as_bytes(),
        )?;
        write("results.arrow", &bytes)?;
        let summary = format!("{:#}\n", study::sweep::summary_json(&sweep, &rows));
        write("summary.json", summary.as_bytes())?;
    }
    let pyarrow = py.import("pyarrow").map_err(|e| {
        let err = message("smc_arm.sweep returns a pyarrow.Table: pip install pyarrow");
        err.set_cause(py, Some(e));
        err
    })?;
    let buffer = pyarrow.call_method1("py_buffer", (pyo3::types::PyBytes::new(py, &bytes),))?;
    let reader = py
        .import("pyarrow.ipc")?
        .call_method1("open_file", (buffer,))?;
    Ok(reader.call_method0("read_all")?.unbind())
}
