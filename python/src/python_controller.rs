//! A controller written in Python: any object with a `compute(t, q, dq, q_ref, dq_ref, ddq_ref)`
//! method returning the torque, called at every control sample with float64 arrays.
//!
//! The five arrays are allocated once per run and refilled before each call (as MuJoCo's
//! `MjData` views are): a controller that keeps one past its call must copy it. The bound
//! method is looked up once, and a NumPy float64 result is read without the sequence protocol.

use control::{ControlError, Controller, Reference};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// The bound `compute` method and its five argument arrays (q, dq, q_ref, dq_ref, ddq_ref).
type Call = (Py<PyAny>, [Py<PyArray1<f64>>; 5]);

/// A Python object as a [`Controller`]. The exception it raises, if any, is kept for the
/// caller to chain (`__cause__`).
pub(crate) struct PythonController {
    name: String,
    object: Py<PyAny>,
    /// The bound `compute` and the argument arrays, made at the first sample.
    call: Option<Call>,
    n: usize,
    sliding: Vec<f64>,
    /// The exception its `compute` raised.
    pub(crate) raised: Option<PyErr>,
}

impl PythonController {
    pub(crate) fn new(name: String, object: Py<PyAny>, n: usize) -> Self {
        Self {
            name,
            object,
            call: None,
            n,
            sliding: vec![0.0; n],
            raised: None,
        }
    }
}

impl Controller for PythonController {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.n
    }

    fn compute(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let fail = |message: String| ControlError::External {
            controller: self.name.clone(),
            t,
            message,
        };
        let n = self.n;
        let result: Result<Vec<f64>, (String, Option<PyErr>)> = Python::attach(|py| {
            if self.call.is_none() {
                let method = self
                    .object
                    .getattr(py, "compute")
                    .map_err(|e| (format!("has no compute method: {e}"), Some(e)))?;
                let array = || PyArray1::<f64>::zeros(py, n, false).unbind();
                self.call = Some((method, [array(), array(), array(), array(), array()]));
            }
            let Some((method, arrays)) = &self.call else {
                return Err(("has no compute method".into(), None));
            };
            for (array, values) in
                arrays
                    .iter()
                    .zip([q, dq, &reference.q, &reference.dq, &reference.ddq])
            {
                // SAFETY: the arrays are this run's own, contiguous float64, and the GIL is
                // held, so no Python code runs while they are written; their length is checked
                // (a controller may have resized one).
                let slice = unsafe { array.bind(py).as_slice_mut() };
                match slice {
                    Ok(slice) if slice.len() == values.len() => slice.copy_from_slice(values),
                    _ => {
                        return Err((
                            "an argument array was resized by the controller".into(),
                            None,
                        ));
                    }
                }
            }
            let [a, b, c, d, e] = arrays;
            let args = (
                t,
                a.bind(py),
                b.bind(py),
                c.bind(py),
                d.bind(py),
                e.bind(py),
            );
            let out = method
                .call1(py, args)
                .map_err(|e| (format!("compute raised {e}"), Some(e)))?;
            let out = out.bind(py);
            if let Ok(array) = out.cast::<PyArray1<f64>>() {
                // SAFETY: read at once under the GIL, no Python code running meanwhile;
                // `as_slice` refuses a non-contiguous array (the extraction below takes it).
                if let Ok(slice) = unsafe { array.as_slice() } {
                    return Ok(slice.to_vec());
                }
            }
            out.extract::<Vec<f64>>().map_err(|e| {
                (
                    format!("compute returned something that is not a sequence of {n} floats"),
                    Some(e),
                )
            })
        });
        match result {
            Ok(values) if values.len() != n => Err(fail(format!(
                "compute returned {} torques: expected {n} (one per joint)",
                values.len()
            ))),
            Ok(values) => {
                if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(fail(format!(
                        "compute returned tau[{i}] = {v}: expected finite torques"
                    )));
                }
                tau.copy_from_slice(&values);
                Ok(())
            }
            Err((message, raised)) => {
                self.raised = raised;
                Err(fail(message))
            }
        }
    }

    fn sliding(&self) -> &[f64] {
        &self.sliding
    }
}
