//! Python values to TOML and back: a dict is written as TOML text and read by the crate's own
//! scenario reader, so that its validation and messages are the crate's.

use crate::errors::parameter;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A Python value as TOML: bool, int, float, str, list/tuple (and NumPy arrays and scalars,
/// through `tolist()`), dict (string keys). `key` names it in messages.
pub fn to_toml(py: Python<'_>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            parameter(
                py,
                key,
                v.clone().unbind(),
                "an integer within the 64-bit range",
            )
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(table(py, key, d)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            out.push(to_toml(py, &format!("{key}[{i}]"), &x?)?);
        }
        return Ok(toml::Value::Array(out));
    }
    // NumPy arrays and scalars: their Python equivalents
    if let Ok(t) = v.getattr("tolist") {
        if let Ok(plain) = t.call0() {
            if !plain.is(v) {
                return to_toml(py, key, &plain);
            }
        }
    }
    Err(parameter(
        py,
        key,
        v.clone().unbind(),
        "a bool, int, float, str, list or dict (what a TOML file can hold)",
    ))
}

/// A dict with string keys as a TOML table; `prefix` names it in messages.
pub fn table(py: Python<'_>, prefix: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let name: String = k
            .extract()
            .map_err(|_| parameter(py, prefix, k.clone().unbind(), "a dict with string keys"))?;
        let full = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        t.insert(name, to_toml(py, &full, &v)?);
    }
    Ok(t)
}

/// A TOML value as a Python object (tables as dicts, arrays as lists).
pub fn from_toml<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(from_toml(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => table_to_dict(py, t)?.into_any(),
    })
}

/// A TOML table as a dict.
pub fn table_to_dict<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, from_toml(py, v)?)?;
    }
    Ok(d)
}

/// A JSON value as a Python object, through Python's `json` module (exact for numbers:
/// serde_json writes the shortest representation that reads back to the same `f64`).
pub fn from_json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// A serialisable value (the crate's parameter structs) as a dict, through TOML.
pub fn serde_dict<'py, T: serde::Serialize>(
    py: Python<'py>,
    v: &T,
) -> PyResult<Bound<'py, PyDict>> {
    let value = toml::Value::try_from(v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    match value {
        toml::Value::Table(t) => table_to_dict(py, &t),
        _ => Ok(PyDict::new(py)),
    }
}
