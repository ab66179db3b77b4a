//! The time domain: Monte Carlo beside PEM (`railvib simulate`).

use crate::arrays::vec1;
use crate::convert::from_json;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use railvib::time::SIMULATED;

/// The result of `Scenario.simulate()`: every per-response quantity as a dict keyed by the
/// response names of `railvib.SIMULATED` (with their units: `car_body_acceleration_m_s2`,
/// …, `wheel1_force_n`, …).
#[pyclass(module = "railvib._railvib", frozen)]
pub struct Simulation {
    /// The response names, in the order of the arrays' last axis.
    #[pyo3(get)]
    pub names: Vec<String>,
    /// σ of each response over the samples (root of the mean of each sample's mean square).
    #[pyo3(get)]
    pub std: Py<PyAny>,
    /// The standard error of each σ.
    #[pyo3(get)]
    pub std_standard_error: Py<PyAny>,
    /// PEM's σ of the same responses, model, band and damping.
    #[pyo3(get)]
    pub pem_std: Py<PyAny>,
    /// σ of the discretised system on the profile's lines (what the run estimates), or `None`
    /// (moving mode, Hertz contact).
    #[pyo3(get)]
    pub expected_std: Py<PyAny>,
    /// Fraction of recorded steps in which each wheel's total force is negative, shape `(4,)`.
    #[pyo3(get)]
    pub loss_of_contact_fraction: Py<PyAny>,
    /// The first sample's record: time, s, shape `(m,)`.
    #[pyo3(get)]
    pub time: Py<PyAny>,
    /// The first sample's record: the responses, shape `(m, 7)` (units of `names`).
    #[pyo3(get)]
    pub record: Py<PyAny>,
    /// The angular frequencies of the Welch estimates, rad/s, shape `(k,)`.
    #[pyo3(get)]
    pub psd_omega: Py<PyAny>,
    /// Per sample, Welch's one-sided PSD per rad/s of each response, shape `(samples, k, 7)`.
    #[pyo3(get)]
    pub psd_samples: Py<PyAny>,
    /// Warnings about the comparison with PEM.
    #[pyo3(get)]
    pub warnings: Vec<String>,
    /// `simulation.json` as a dict.
    #[pyo3(get)]
    pub summary: Py<PyAny>,
    /// The crate's result, for `write`.
    inner: railvib::study::simulate::SimulationResult,
}

fn named<'py>(py: Python<'py>, v: &[f64; 7]) -> PyResult<Py<PyAny>> {
    let d = PyDict::new(py);
    for (k, x) in SIMULATED.iter().zip(v) {
        d.set_item(*k, *x)?;
    }
    Ok(d.into_any().unbind())
}

impl Simulation {
    pub fn new(py: Python<'_>, r: &railvib::study::simulate::SimulationResult) -> PyResult<Self> {
        let mc = &r.monte_carlo;
        let m = mc.first.len();
        let time: Vec<f64> = mc.first.iter().map(|(t, _)| *t).collect();
        let record = ndarray::Array2::from_shape_fn((m, 7), |(i, k)| mc.first[i].1[k]);
        let (s, k) = (mc.psd_samples.len(), mc.psd_omega.len());
        let psd = ndarray::Array3::from_shape_fn((s, k, 7), |(i, j, q)| mc.psd_samples[i][j][q]);
        let expected = match r.discretisation() {
            Some(d) => named(py, &d.expected_std)?,
            None => py.None(),
        };
        Ok(Self {
            names: SIMULATED.iter().map(|s| s.to_string()).collect(),
            std: named(py, &mc.std)?,
            std_standard_error: named(py, &mc.std_standard_error)?,
            pem_std: named(py, &r.pem_std)?,
            expected_std: expected,
            loss_of_contact_fraction: vec1(py, mc.loss_of_contact_fraction.to_vec()),
            time: vec1(py, time),
            record: record.into_pyarray(py).into_any().unbind(),
            psd_omega: vec1(py, mc.psd_omega.clone()),
            psd_samples: psd.into_pyarray(py).into_any().unbind(),
            warnings: r.warnings(),
            summary: from_json(py, &r.json())?.unbind(),
            inner: r.clone(),
        })
    }
}

#[pymethods]
impl Simulation {
    /// Writes the files of `railvib simulate` into the folder `dir` (created if missing):
    /// `simulation.json`, `time_history.csv`, `psd_estimate.csv` and the SVG pictures, all of
    /// them or, on any failure, none. A file that cannot be written raises `FileError`.
    fn write(&self, py: Python<'_>, dir: std::path::PathBuf) -> PyResult<()> {
        use crate::errors::IntoPy;
        py.detach(|| self.inner.write(&dir)).py(py)
    }

    fn __repr__(&self) -> String {
        format!("Simulation(names={:?})", self.names)
    }
}
