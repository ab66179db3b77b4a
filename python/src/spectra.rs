//! Irregularity spectra, profile samples and Welch's estimate.

use crate::arrays::{f64_vec, vec1};
use crate::errors::{parameter, IntoPy};
use pyo3::prelude::*;
use railvib::irregularity::{IrregularitySpectrum, Tabulated};
use railvib::profile::ProfileSpec;
use std::path::Path;
use std::sync::Arc;

/// A one-sided vertical irregularity spectrum `S_r(Ω)`, m²/(rad/m), Ω in rad/m: by name as a
/// scenario's `excitation.spectrum` (`"paper"` eq. 30, `"fra-1"` … `"fra-6"`,
/// `"german-low"`, `"german-high"`), or measured (`Spectrum.table`).
#[pyclass(module = "railvib._railvib", frozen)]
#[derive(Clone)]
pub struct Spectrum {
    pub inner: Arc<dyn IrregularitySpectrum>,
    key: String,
}

impl Spectrum {
    pub fn from_box(b: Box<dyn IrregularitySpectrum>, key: String) -> Self {
        Self {
            inner: Arc::from(b),
            key,
        }
    }
}

/// Each value of `v` finite and > 0, or a `ParameterError` naming `name` and the entry.
fn check_positive(py: Python<'_>, name: &str, v: &[f64]) -> PyResult<()> {
    match v
        .iter()
        .enumerate()
        .find(|(_, &x)| !(x.is_finite() && x > 0.0))
    {
        None => Ok(()),
        Some((i, &x)) => Err(parameter(
            py,
            name,
            x.into_pyobject(py)?.into_any().unbind(),
            &format!("finite and > 0 (entry {i})"),
        )),
    }
}

#[pymethods]
impl Spectrum {
    /// The spectrum of name `name`, read as the scenario key `excitation.spectrum` (the same
    /// names, validation and messages).
    #[new]
    #[pyo3(signature = (name="paper"))]
    fn new(py: Python<'_>, name: &str) -> PyResult<Self> {
        let text = format!(
            "[excitation]\nspectrum = {}\n",
            toml::Value::String(name.to_string())
        );
        let sc = railvib::study::Scenario::from_toml_str(&text, "<Spectrum>", Path::new("."))
            .py(py)
            .inspect_err(|e| {
                let _ = e.value(py).setattr("value", name);
            })?;
        Ok(Self::from_box(sc.spectrum.as_dyn(), sc.spectrum.key()))
    }

    /// A measured spectrum: `S_r` (m²/(rad/m)) at the wavenumbers `wavenumber` (rad/m,
    /// ascending), interpolated linearly in log–log and extrapolated with the end slopes.
    #[staticmethod]
    fn table(
        py: Python<'_>,
        wavenumber: &Bound<'_, PyAny>,
        psd: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let om = f64_vec(py, "wavenumber", wavenumber)?;
        let s = f64_vec(py, "psd", psd)?;
        if om.len() != s.len() {
            return Err(parameter(
                py,
                "psd",
                s.len().into_pyobject(py)?.into_any().unbind(),
                &format!("as many values as wavenumbers ({})", om.len()),
            ));
        }
        let points: Vec<(f64, f64)> = om.into_iter().zip(s).collect();
        let t = Tabulated::new(&points).py(py)?;
        Ok(Self::from_box(Box::new(t), "table".into()))
    }

    /// `S_r(Ω)` at the wavenumbers `wavenumber` (rad/m, > 0), m²/(rad/m): shape as given
    /// (flattened to one dimension).
    fn psd(&self, py: Python<'_>, wavenumber: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let om = f64_vec(py, "wavenumber", wavenumber)?;
        check_positive(py, "wavenumber", &om)?;
        Ok(vec1(py, om.iter().map(|&o| self.inner.psd(o)).collect()))
    }

    /// The temporal PSD at speed `speed` (m/s): `S̃(ω) = S_r(ω/V)/V`, m²/(rad/s) (eq. 9), at
    /// the angular frequencies `omega` (rad/s, > 0).
    fn temporal(
        &self,
        py: Python<'_>,
        omega: &Bound<'_, PyAny>,
        speed: f64,
    ) -> PyResult<Py<PyAny>> {
        let w = f64_vec(py, "omega", omega)?;
        check_positive(py, "omega", &w)?;
        check_positive(py, "speed", &[speed])?;
        Ok(vec1(
            py,
            w.iter()
                .map(|&o| self.inner.temporal_psd(o, speed))
                .collect(),
        ))
    }

    /// A short name for reports.
    #[getter]
    fn name(&self) -> String {
        self.inner.name()
    }

    /// The scenario-file name of the spectrum (`"paper"`, `"fra-3"`, …; `"table"` for a
    /// measured one).
    #[getter]
    fn key(&self) -> String {
        self.key.clone()
    }

    /// `(Ω_min, Ω_max)` in rad/m over which the spectrum is valid, or `None` if its source
    /// states no range.
    #[getter]
    fn valid_wavenumbers(&self) -> Option<(f64, f64)> {
        self.inner.valid_wavenumbers()
    }

    /// Wavenumbers (rad/m) where the spectrum jumps.
    #[getter]
    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints()
    }

    fn __repr__(&self) -> String {
        format!("Spectrum({:?})", self.key)
    }
}

fn spec(length: f64, spacing: f64, wavelength_min: f64, wavelength_max: f64) -> ProfileSpec {
    ProfileSpec {
        length,
        spacing,
        wavelength_min,
        wavelength_max,
    }
}

/// Sample `index` of the irregularity profiles of `spectrum` for `seed`: periodic of period
/// `length` m, every `spacing` m, with the wavelengths from `wavelength_min` to
/// `wavelength_max` m (random phases, ChaCha8, reproducible). Returns `(x, z)` in m.
#[pyfunction]
#[pyo3(signature = (spectrum, length, spacing, wavelength_min, wavelength_max, seed=1, index=0))]
#[allow(clippy::too_many_arguments)]
pub fn profile_sample(
    py: Python<'_>,
    spectrum: &Spectrum,
    length: f64,
    spacing: f64,
    wavelength_min: f64,
    wavelength_max: f64,
    seed: u64,
    index: u64,
) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
    let s = spec(length, spacing, wavelength_min, wavelength_max);
    let p = py
        .detach(|| railvib::profile::sample(spectrum.inner.as_ref(), &s, seed, index))
        .py(py)?;
    Ok((vec1(py, p.x), vec1(py, p.z)))
}

/// Samples `0 .. count` of `profile_sample` (in parallel when `parallel`, bit-identical to one
/// by one). Returns `(x, z)`: `x` of shape `(n,)`, `z` of shape `(count, n)`, in m; at most
/// 2^24 values in all.
#[pyfunction]
#[pyo3(signature = (spectrum, length, spacing, wavelength_min, wavelength_max, count, seed=1, parallel=true))]
#[allow(clippy::too_many_arguments)]
pub fn profile_samples(
    py: Python<'_>,
    spectrum: &Spectrum,
    length: f64,
    spacing: f64,
    wavelength_min: f64,
    wavelength_max: f64,
    count: u64,
    seed: u64,
    parallel: bool,
) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
    let s = spec(length, spacing, wavelength_min, wavelength_max);
    s.validate().py(py)?;
    // the samples are one array: at most as many values as the crate allows one profile
    let max = railvib::profile::MAX_POINTS as u64;
    if count.saturating_mul(s.points() as u64) > max {
        return Err(parameter(
            py,
            "count",
            count.into_pyobject(py)?.into_any().unbind(),
            &format!(
                "at most {} samples of {} points (count x points <= {max}, railvib::profile::MAX_POINTS)",
                max / s.points().max(1) as u64,
                s.points()
            ),
        ));
    }
    let ps = py
        .detach(|| railvib::profile::samples(spectrum.inner.as_ref(), &s, seed, count, parallel))
        .py(py)?;
    let n = ps.first().map_or_else(|| s.points(), |p| p.z.len());
    let x: Vec<f64> = ps.first().map_or_else(
        || (0..n).map(|i| i as f64 * spacing).collect(),
        |p| p.x.clone(),
    );
    let z = ndarray::Array2::from_shape_fn((ps.len(), n), |(i, j)| ps[i].z[j]);
    Ok((
        vec1(py, x),
        numpy::IntoPyArray::into_pyarray(z, py).into_any().unbind(),
    ))
}

/// The mean square of every sample of `profile_sample` with these arguments (the midpoint
/// rule of `∫ S_r dΩ` over the band's lines), m².
#[pyfunction]
pub fn mean_square(
    py: Python<'_>,
    spectrum: &Spectrum,
    length: f64,
    spacing: f64,
    wavelength_min: f64,
    wavelength_max: f64,
) -> PyResult<f64> {
    let s = spec(length, spacing, wavelength_min, wavelength_max);
    railvib::profile::mean_square(spectrum.inner.as_ref(), &s).py(py)
}

/// Welch's estimate of the one-sided PSD of `z` sampled every `dx` (m, giving per rad/m; or s,
/// per rad/s): Hann segments of `segment` points, 50 % overlap. Returns `(Omega, S)`:
/// wavenumbers in rad/m (or rad/s) and the PSD in units of z² per rad/m (or per rad/s).
#[pyfunction]
pub fn welch(
    py: Python<'_>,
    z: &Bound<'_, PyAny>,
    dx: f64,
    segment: usize,
) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
    let z = f64_vec(py, "z", z)?;
    let (om, s) = py
        .detach(|| railvib::profile::welch(&z, dx, segment))
        .py(py)?;
    Ok((vec1(py, om), vec1(py, s)))
}
