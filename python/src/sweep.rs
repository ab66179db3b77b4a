//! Sweeps over scenario keys (`railvib sweep`): the crate's `Sweep`, its cases computed in
//! blocks with the GIL released, Ctrl-C checked and progress reported between blocks.

use crate::errors::{parameter, to_py, IntoPy};
use crate::scenario::Scenario;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use railvib::c64;
use railvib::study::{CaseFailure, Sweep};

/// The table of a sweep: one row per case (axis values, σ, indices), failed cases NaN.
#[pyclass(module = "railvib._railvib", frozen, get_all)]
pub struct SweepTable {
    /// The column names: the swept keys, then `car_body_acceleration_m_s2`, … (as
    /// `sweep.csv`: σ with units, `sperling_wz`, `iso2631_wk_rms_m_s2`,
    /// `sigma_max_relative_error`).
    pub header: Vec<String>,
    /// The table, shape `(cases, columns)`.
    pub rows: Py<PyAny>,
    /// Each column by name, shape `(cases,)`.
    pub columns: Py<PyAny>,
    /// The cases that failed at run time: their exceptions (`ParameterError`,
    /// `NumericalError`, …) with `case_index` and `case_values`; their rows are NaN.
    pub failures: Py<PyAny>,
}

#[pymethods]
impl SweepTable {
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.rows.bind(py).len()
    }

    fn __repr__(&self) -> String {
        format!("SweepTable(header={:?})", self.header)
    }
}

/// The cases of a sweep: the product of axes (one crate `Sweep`), or a list of cases (one
/// single-case `Sweep` each, so that each is validated as the crate validates a case).
enum Cases {
    Grid(Box<Sweep>),
    List(Vec<Sweep>),
}

impl Cases {
    fn len(&self) -> usize {
        match self {
            Cases::Grid(s) => s.len(),
            Cases::List(v) => v.len(),
        }
    }

    fn header(&self) -> Vec<String> {
        match self {
            Cases::Grid(s) => s.header(),
            Cases::List(v) => v.first().map(Sweep::header).unwrap_or_default(),
        }
    }

    /// The outcomes of the cases `range`, in order (in parallel when `parallel`).
    fn compute(
        &self,
        range: std::ops::Range<usize>,
        parallel: bool,
    ) -> railvib::Result<Vec<Result<Vec<f64>, CaseFailure>>> {
        match self {
            Cases::Grid(s) => {
                let mut out = Vec::with_capacity(range.len());
                s.stream::<c64>(range, parallel, &|_, _| {}, &mut |_, o| {
                    out.push(o);
                    Ok(())
                })?;
                Ok(out)
            }
            Cases::List(v) => {
                let idx: Vec<usize> = range.collect();
                let outs = railvib::coupled::sweep::map(&idx, parallel, |&i| {
                    let mut one = None;
                    let r = v[i].stream::<c64>(0..1, false, &|_, _| {}, &mut |_, o| {
                        one = Some(o);
                        Ok(())
                    });
                    (r, one)
                });
                idx.iter()
                    .zip(outs)
                    .map(|(&i, (r, one))| {
                        r?;
                        Ok(one
                            .expect("a one-case sweep hands on one outcome")
                            .map_err(|mut f| {
                                f.index = i;
                                f
                            }))
                    })
                    .collect()
            }
        }
    }
}

/// An axis as the crate's `--set KEY=v1,v2,…` (each value written so that it reads back to
/// the same `f64`).
fn set_arg(key: &str, values: &[f64]) -> String {
    let v: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
    format!("{key}={}", v.join(","))
}

fn cases_of(py: Python<'_>, base: &Scenario, cases: &Bound<'_, PyAny>) -> PyResult<Cases> {
    if let Ok(d) = cases.cast::<PyDict>() {
        let mut sets = Vec::new();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let values = crate::arrays::f64_vec(py, &key, &v)?;
            if values.is_empty() {
                return Err(parameter(
                    py,
                    &key,
                    v.unbind(),
                    "at least one value (an axis of the sweep)",
                ));
            }
            sets.push(set_arg(&key, &values));
        }
        let s = py.detach(|| Sweep::new(&base.inner, &sets)).py(py)?;
        return Ok(Cases::Grid(Box::new(s)));
    }
    let list = cases.cast::<PyList>().map_err(|_| {
        parameter(
            py,
            "cases",
            cases.clone().unbind(),
            "a dict {key: values} (every combination) or a list of dicts {key: value} (one per case)",
        )
    })?;
    let mut keys: Option<Vec<String>> = None;
    let mut sets_per_case = Vec::new();
    for (i, c) in list.iter().enumerate() {
        let d = c.cast::<PyDict>().map_err(|_| {
            parameter(
                py,
                &format!("cases[{i}]"),
                c.clone().unbind(),
                "a dict {key: value}",
            )
        })?;
        let mut ks = Vec::new();
        let mut sets = Vec::new();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let x: f64 = v.extract().map_err(|_| {
                parameter(
                    py,
                    &format!("cases[{i}].{key}"),
                    v.clone().unbind(),
                    "a number",
                )
            })?;
            sets.push(set_arg(&key, &[x]));
            ks.push(key);
        }
        match &keys {
            None => keys = Some(ks),
            Some(first) if *first != ks => {
                return Err(parameter(
                    py,
                    &format!("cases[{i}]"),
                    c.clone().unbind(),
                    &format!("the keys of cases[0], in that order: {first:?}"),
                ))
            }
            Some(_) => {}
        }
        sets_per_case.push(sets);
    }
    let mut sweeps = Vec::with_capacity(sets_per_case.len());
    for (i, sets) in sets_per_case.iter().enumerate() {
        let s = py
            .detach(|| Sweep::new(&base.inner, sets))
            .map_err(|e| railvib::Error::Case {
                index: i,
                values: sets.join(", "),
                source: Box::new(e),
            })
            .py(py)?;
        sweeps.push(s);
    }
    Ok(Cases::List(sweeps))
}

/// Cases per block between two checks for Ctrl-C and two progress reports: two per thread
/// when parallel, one otherwise.
fn block(parallel: bool) -> usize {
    if parallel {
        2 * std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        1
    }
}

/// A sweep of `base` over scenario keys: `cases` is a dict `{key: values}` (every
/// combination, the last key varying fastest, as `railvib sweep --set`) or a list of dicts
/// `{key: value}` (one per case, the same keys in each). Every case is validated before
/// anything is computed (a `ParameterError` names the first case refused). The GIL is
/// released while cases are computed; between blocks of cases Ctrl-C is checked (raising
/// `KeyboardInterrupt`) and `progress(done, total)` is called, if given. A case that fails at
/// run time does not stop the sweep: its row is NaN and its exception is in `failures`.
#[pyfunction]
#[pyo3(signature = (base, cases, parallel=true, progress=None))]
pub fn sweep(
    py: Python<'_>,
    base: &Scenario,
    cases: &Bound<'_, PyAny>,
    parallel: bool,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<SweepTable> {
    let cases = cases_of(py, base, cases)?;
    let header = cases.header();
    let (n, ncol) = (cases.len(), header.len());
    let mut rows = ndarray::Array2::<f64>::from_elem((n, ncol), f64::NAN);
    let failures = PyList::empty(py);
    let step = block(parallel);
    let mut start = 0;
    while start < n {
        let end = (start + step).min(n);
        let outs = py.detach(|| cases.compute(start..end, parallel)).py(py)?;
        for (i, o) in (start..end).zip(outs) {
            match o {
                Ok(row) => {
                    for (j, v) in row.into_iter().enumerate().take(ncol) {
                        rows[[i, j]] = v;
                    }
                }
                Err(f) => {
                    for (j, v) in f.values.iter().enumerate().take(ncol) {
                        rows[[i, j]] = *v;
                    }
                    let values = header
                        .iter()
                        .zip(&f.values)
                        .map(|(k, x)| format!("{k} = {x:?}"))
                        .collect::<Vec<_>>()
                        .join(", ");
                    let e = to_py(
                        py,
                        railvib::Error::Case {
                            index: i,
                            values,
                            source: Box::new(f.error),
                        },
                    );
                    failures.append(e.value(py))?;
                }
            }
        }
        start = end;
        py.check_signals()?;
        if let Some(p) = progress {
            if !p.is_none() {
                p.call1((start, n))?;
            }
        }
    }
    let columns = PyDict::new(py);
    for (j, name) in header.iter().enumerate() {
        columns.set_item(name, rows.column(j).to_owned().into_pyarray(py))?;
    }
    Ok(SweepTable {
        header,
        rows: rows.into_pyarray(py).into_any().unbind(),
        columns: columns.into_any().unbind(),
        failures: failures.into_any().unbind(),
    })
}
