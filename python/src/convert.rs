//! Python values to the TOML a scenario file would hold (law tables given as dicts), and
//! sequences to f64 vectors of a checked length.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::error::message;

/// A Python value as TOML: bool, int, float, str, list or tuple, dict (str keys).
pub(crate) fn toml_value(value: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return toml_table(dict, at).map(toml::Value::Table);
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (k, item) in value.try_iter()?.enumerate() {
            items.push(toml_value(&item?, &format!("{at}[{k}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // NumPy arrays and scalars: through their float values.
    if let Ok(v) = value.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    if let Ok(v) = value.extract::<Vec<f64>>() {
        return Ok(toml::Value::Array(
            v.into_iter().map(toml::Value::Float).collect(),
        ));
    }
    Err(message(format!(
        "{at} = {}: expected a number, a string, a bool, a list or a dict",
        value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
    )))
}

/// A dict of str keys as a TOML table.
pub(crate) fn toml_table(dict: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| message(format!("{at}: every key must be a str")))?;
        let here = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        table.insert(key, toml_value(&value, &here)?);
    }
    Ok(table)
}

/// A sequence of `n` floats (a NumPy array, a list, a tuple), or an error naming it.
pub(crate) fn vector(value: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = value
        .extract()
        .map_err(|_| message(format!("{what}: expected a sequence of {n} floats")))?;
    if v.len() != n {
        return Err(message(format!(
            "{what} has {} entries: expected {n} (one per joint)",
            v.len()
        )));
    }
    Ok(v)
}
