//! The one exception class, and Rust errors turned into it with their whole chain of causes.

use pyo3::PyErr;

pyo3::create_exception!(
    smc_arm,
    Error,
    pyo3::exceptions::PyValueError,
    "An error of smc_arm: the file, key, value and what was expected, as the Rust library says it."
);

/// `e` and its sources, each once (a message that already quotes its source is not repeated).
pub(crate) fn text(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let part = s.to_string();
        if !out.contains(&part) {
            out.push_str(": ");
            out.push_str(&part);
        }
        source = s.source();
    }
    out
}

/// `smc_arm.Error` of a Rust error.
pub(crate) fn error(e: impl std::error::Error) -> PyErr {
    Error::new_err(text(&e))
}

/// `smc_arm.Error` of a message.
pub(crate) fn message(text: impl Into<String>) -> PyErr {
    Error::new_err(text.into())
}
