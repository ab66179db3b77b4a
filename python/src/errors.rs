//! `railvib::Error` as Python exceptions: every variant mapped to a class of
//! `railvib._errors` (defined in Python, so that `ParameterError` can be a `ValueError` and
//! `NumericalError` a `RuntimeError`), with the variant's fields as attributes.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use railvib::Error;

/// The exception classes, by name, from `railvib._errors`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("railvib._errors")?.getattr(name)
}

/// An exception of class `name` with message `msg` and the attributes `attrs`.
fn build(py: Python<'_>, name: &str, msg: &str, attrs: &[(&str, Py<PyAny>)]) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let exc = class(py, name)?.call1((msg,))?;
        for (k, v) in attrs {
            exc.setattr(*k, v.bind(py))?;
        }
        Ok(PyErr::from_value(exc))
    })();
    made.unwrap_or_else(|e| e)
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Py<PyAny> {
    use pyo3::IntoPyObjectExt;
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// `railvib.ParameterError` for bad input found by the bindings themselves (a wrong shape, an
/// unknown response name): the key, the value given and what is allowed.
pub fn parameter(py: Python<'_>, key: &str, value: Py<PyAny>, allowed: &str) -> PyErr {
    let shown = value
        .bind(py)
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    let msg = format!("invalid parameter `{key}` = {shown}: must be {allowed}");
    build(
        py,
        "ParameterError",
        &msg,
        &[
            ("key", obj(py, key)),
            ("value", value),
            ("allowed", obj(py, allowed)),
            ("reason", obj(py, format!("must be {allowed}"))),
            ("source", py.None()),
            ("line", py.None()),
        ],
    )
}

/// The exception for `e`: `ParameterError` for bad input (`InvalidParameter`,
/// `InvalidInput`, `Scenario`), `NumericalError` for numerical refusals (`Singular`,
/// `NonFinite`, `Precision`, `Linalg`, `NoValues`), `FileError` (an `OSError`) for files,
/// `RailvibError` for the rest; a sweep's `Case` as the class of its cause, with the case.
pub fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let msg = e.to_string();
    let none = || py.None();
    match e {
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => build(
            py,
            "ParameterError",
            &msg,
            &[
                ("key", obj(py, name)),
                ("value", obj(py, value)),
                ("allowed", obj(py, allowed)),
                ("reason", obj(py, format!("must be {allowed}"))),
                ("source", none()),
                ("line", none()),
            ],
        ),
        Error::InvalidInput { name, reason } => build(
            py,
            "ParameterError",
            &msg,
            &[
                ("key", obj(py, name)),
                ("value", none()),
                ("allowed", none()),
                ("reason", obj(py, reason)),
                ("source", none()),
                ("line", none()),
            ],
        ),
        Error::Scenario {
            file,
            key,
            reason,
            line,
        } => build(
            py,
            "ParameterError",
            &msg,
            &[
                ("key", obj(py, key)),
                ("value", none()),
                ("allowed", none()),
                ("reason", obj(py, reason)),
                ("source", obj(py, file)),
                ("line", obj(py, line)),
            ],
        ),
        Error::Singular { what, omega } | Error::NonFinite { what, omega } => numerical(
            py,
            &msg,
            omega,
            what,
            &[("measured", none()), ("bound", none())],
        ),
        Error::Precision {
            scalar,
            omega,
            what,
            measured,
            bound,
        } => numerical(
            py,
            &msg,
            omega,
            what,
            &[
                ("measured", obj(py, measured)),
                ("bound", obj(py, bound)),
                ("scalar", obj(py, scalar)),
            ],
        ),
        Error::Linalg(_) => build(
            py,
            "NumericalError",
            &msg,
            &[("omega", none()), ("what", obj(py, "LAPACK"))],
        ),
        Error::NoValues { what, reason } => build(
            py,
            "NumericalError",
            &msg,
            &[
                ("omega", none()),
                ("what", obj(py, what)),
                ("reason", obj(py, reason)),
            ],
        ),
        Error::Io(_) => build(py, "FileError", &msg, &[("path", none())]),
        Error::File { path, .. } => build(
            py,
            "FileError",
            &msg,
            &[("path", obj(py, path.display().to_string()))],
        ),
        Error::Case {
            index,
            values,
            source,
        } => {
            let err = to_py(py, *source);
            let exc = err.value(py);
            // the cause's class and attributes, with the case and the whole message
            let _ = exc.setattr("case_index", index);
            let _ = exc.setattr("case_values", values);
            let _ = exc.setattr("args", (msg,));
            err
        }
        other => build(py, "RailvibError", &other.to_string(), &[]),
    }
}

fn numerical(
    py: Python<'_>,
    msg: &str,
    omega: f64,
    what: &str,
    more: &[(&str, Py<PyAny>)],
) -> PyErr {
    let mut attrs = vec![("omega", obj(py, omega)), ("what", obj(py, what))];
    attrs.extend(more.iter().map(|(k, v)| (*k, v.clone_ref(py))));
    build(py, "NumericalError", msg, &attrs)
}

/// Maps a crate result to a Python one.
pub trait IntoPy<T> {
    /// The result with a Python exception in place of a `railvib::Error`.
    fn py(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for railvib::Result<T> {
    fn py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| to_py(py, e))
    }
}

/// Sets `value` on a `ParameterError` from the key's entry in `given` (a nested dict the
/// scenario was made from, keys `section.name`), when it has one: a scenario's messages name
/// the key but carry the value as text only.
pub fn with_given_value(py: Python<'_>, err: PyErr, given: &Bound<'_, PyDict>) -> PyErr {
    let exc = err.value(py);
    let Ok(key) = exc.getattr("key").and_then(|k| k.extract::<String>()) else {
        return err;
    };
    let mut at: Bound<'_, PyAny> = given.clone().into_any();
    for part in key.split('.') {
        match at.get_item(part) {
            Ok(v) => at = v,
            Err(_) => return err,
        }
    }
    let _ = exc.setattr("value", at);
    err
}
