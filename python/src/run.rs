//! `smc_arm.Run`: one controller's run, its recorded series as NumPy arrays and its metrics.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One controller's run of a scenario.
///
/// `controller`, `status` ("complete", "diverged" or "interrupted"), `reason` (None, or why it
/// stopped), the series at the record rate as float64 arrays (`t`: samples; `q`, `dq`, `q_ref`,
/// `dq_ref`, `e`, `tau`, `tau_p`, `s`: samples x joints, SI units, radians), the bands of
/// `tau`, `s` and `e` between recorded samples (`tau_band`, `s_band`, `e_band`) and `metrics`,
/// a dict with the keys `paper_table --json` writes (`rmse_deg`, `max_abs_e_after_deg`,
/// `rms_tau`, `max_abs_tau`, `torque_tv_per_s`, `reach_time_s`, ...).
#[pyclass(name = "Run", module = "smc_arm", frozen)]
pub struct Run {
    controller: String,
    status: String,
    reason: Option<String>,
    recording: control::Recording,
    metrics: String,
    wall_s: f64,
}

impl Run {
    /// The run of `run` on `model`.
    pub(crate) fn of(run: control::Run, model: &dynamics::Model) -> Self {
        let kinds = study::units::joint_kinds(model);
        let metrics = study::ReportedMetrics::of(&run.metrics, &kinds);
        let status = match &run.stop {
            None => "complete",
            Some(control::SimulationError::Interrupted { .. }) => "interrupted",
            Some(_) => "diverged",
        };
        let reason = run.stop.as_ref().map(|s| s.to_string());
        Self {
            controller: run.controller.clone(),
            status: status.into(),
            reason,
            metrics: serde_json::to_string(&metrics).unwrap_or_else(|_| "{}".into()),
            wall_s: run.wall_s,
            recording: run.recording,
        }
    }

    fn series<'py>(&self, py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray2<f64>> {
        let n = self.recording.n.max(1);
        let rows: Vec<Vec<f64>> = values.chunks(n).map(<[f64]>::to_vec).collect();
        PyArray2::from_vec2(py, &rows).unwrap_or_else(|_| PyArray2::zeros(py, [0, n], false))
    }

    /// `band` as a dict of `min`, `max` and `mean`, each samples x joints.
    fn band<'py>(
        &self,
        py: Python<'py>,
        band: &control::SeriesBand,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("min", self.series(py, &band.min))?;
        dict.set_item("max", self.series(py, &band.max))?;
        dict.set_item("mean", self.series(py, &band.mean))?;
        Ok(dict)
    }
}

#[pymethods]
impl Run {
    /// The controller's label (its law's name; `name_2`, ... for a second run of one law).
    #[getter]
    fn controller(&self) -> &str {
        &self.controller
    }
    /// "complete", "diverged" or "interrupted".
    #[getter]
    fn status(&self) -> &str {
        &self.status
    }
    /// None for a complete run, else why it stopped.
    #[getter]
    fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }
    /// Sample times, s.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.recording.t)
    }
    /// Joint positions, rad (m), samples x joints.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.q)
    }
    /// Joint velocities, samples x joints.
    #[getter]
    fn dq<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.dq)
    }
    /// The reference q_d, samples x joints.
    #[getter]
    fn q_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.q_d)
    }
    /// The reference velocity, samples x joints.
    #[getter]
    fn dq_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.dq_d)
    }
    /// The tracking error q - q_d, samples x joints.
    #[getter]
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.e)
    }
    /// The applied (possibly saturated) torque, N m (N), samples x joints.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.tau)
    }
    /// The perturbation torque, samples x joints.
    #[getter]
    fn tau_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.tau_p)
    }
    /// The sliding variable (s, or sigma for SFSSMC), samples x joints.
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.series(py, &self.recording.s)
    }
    /// The torque's band between recorded samples: a dict of `min`, `max` and `mean`, each
    /// samples x joints, over the control samples each recorded sample stands for (those since
    /// the previous one, itself included). Where the record rate is below the control rate, a
    /// chatter that `tau` alone would alias shows here; equal to `tau` where every control
    /// sample is recorded.
    #[getter]
    fn tau_band<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.band(py, &self.recording.tau_band)
    }
    /// The sliding variable's band between recorded samples, as `tau_band`.
    #[getter]
    fn s_band<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.band(py, &self.recording.s_band)
    }
    /// The tracking error's band between recorded samples, as `tau_band`.
    #[getter]
    fn e_band<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.band(py, &self.recording.e_band)
    }
    /// The metrics, as `paper_table --json` writes them.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.metrics,))
    }
    /// Wall-clock time of the run's loop, s.
    #[getter]
    fn wall_s(&self) -> f64 {
        self.wall_s
    }
    fn __repr__(&self) -> String {
        format!(
            "Run(controller={:?}, status={:?}, samples={})",
            self.controller,
            self.status,
            self.recording.t.len()
        )
    }
}
