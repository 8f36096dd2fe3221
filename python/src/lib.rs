//! `smc_arm` for Python: the dynamics of any URDF, scenarios, runs (registered laws and
//! controllers written in Python) and sweeps, with NumPy float64 arrays in and out. Errors are
//! one exception class, `smc_arm.Error` (a `ValueError`), carrying the Rust error's full text;
//! runs and sweeps release the GIL and answer Ctrl-C between samples.

use pyo3::prelude::*;

mod convert;
mod error;
mod model;
mod python_controller;
mod run;
mod scenario;
mod wait;

pub use error::Error;

/// The module.
#[pymodule]
fn smc_arm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<model::Model>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<run::Run>()?;
    m.add_function(wrap_pyfunction!(scenario::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::laws, m)?)?;
    Ok(())
}
