//! NumPy arrays in and out.

use crate::errors::parameter;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// Any array-like of numbers (a float, a list, a NumPy array) as a flat vector of `f64`, with
/// at most one dimension; `name` names it in messages.
pub fn f64_vec(py: Python<'_>, name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (v, "float64")).map_err(|_| {
        parameter(
            py,
            name,
            v.clone().unbind(),
            "an array-like of real numbers",
        )
    })?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim > 1 {
        return Err(parameter(
            py,
            name,
            arr.getattr("shape")?.unbind(),
            "a number or a one-dimensional array-like (this shape has more dimensions)",
        ));
    }
    let flat = np.call_method1("ascontiguousarray", (arr.call_method0("ravel")?,))?;
    let a = flat.cast::<PyArray1<f64>>()?;
    Ok(a.readonly().as_slice()?.to_vec())
}

/// A vector as a one-dimensional NumPy array (moved, not copied).
pub fn vec1(py: Python<'_>, v: Vec<f64>) -> Py<PyAny> {
    v.into_pyarray(py).into_any().unbind()
}
