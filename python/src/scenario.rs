//! Scenarios (TOML files or dicts, read by the crate), their runs and their track tables.

use crate::arrays::vec1;
use crate::convert::{from_json, table_to_dict};
use crate::errors::{with_given_value, IntoPy};
use crate::model::CoupledModel;
use crate::params::{TrackParams, VehicleParams};
use crate::spectra::Spectrum;
use num_complex::Complex64;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use railvib::c64;
use railvib::study::run::{run_responses, sigma_key};
use railvib::study::Scenario as RsScenario;
use std::path::PathBuf;

/// A scenario: a vehicle, a track, an excitation and an analysis, every key optional with the
/// paper's defaults (the crate's scenario files; SI units unless a key says otherwise, e.g.
/// `excitation.speed_kmh`). Unknown keys, bad values and keys a command does not read are
/// refused with a `ParameterError` naming the key.
#[pyclass(module = "railvib._railvib", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: RsScenario,
}

#[pymethods]
impl Scenario {
    /// The paper's scenario (every key at its default: 100 km/h, eq. 30, 0.5–1000 Hz).
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: RsScenario::paper(),
        }
    }

    /// Reads a scenario file (TOML).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py.detach(|| RsScenario::from_file(&path)).py(py)?;
        Ok(Self { inner })
    }

    /// Reads scenario text (TOML); `source` names it in messages, `base_dir` resolves a
    /// tabulated spectrum's path.
    #[staticmethod]
    #[pyo3(signature = (text, source="<string>", base_dir=None))]
    fn from_toml(
        py: Python<'_>,
        text: &str,
        source: &str,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let inner = RsScenario::from_toml_str(text, source, &dir).py(py)?;
        Ok(Self { inner })
    }

    /// A scenario from a dict of sections (`{"excitation": {"speed_kmh": 120.0}, ...}`), as
    /// the file with those keys: written as TOML and read by the crate's reader. A
    /// `ParameterError` carries the key (`section.name`) and the value given.
    #[staticmethod]
    #[pyo3(signature = (sections, base_dir=None))]
    fn from_dict(
        py: Python<'_>,
        sections: &Bound<'_, PyDict>,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let inner = crate::params::scenario_of_sections(py, sections, "<dict>", &dir)?;
        Ok(Self { inner })
    }

    /// A copy with the keys of `edits` (`{"section.name": value}`, numbers) set and validated:
    /// a case of a sweep.
    fn with_values(&self, py: Python<'_>, edits: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut pairs: Vec<(String, f64)> = Vec::new();
        for (k, v) in edits.iter() {
            let key: String = k.extract()?;
            let value: f64 = v
                .extract()
                .map_err(|_| crate::errors::parameter(py, &key, v.clone().unbind(), "a number"))?;
            pairs.push((key, value));
        }
        let refs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let nested = PyDict::new(py);
        for (k, v) in &pairs {
            if let Some((s, n)) = k.split_once('.') {
                let sec = match nested.get_item(s)? {
                    Some(d) => d.cast_into::<PyDict>()?,
                    None => {
                        let d = PyDict::new(py);
                        nested.set_item(s, &d)?;
                        d
                    }
                };
                sec.set_item(n, v)?;
            }
        }
        let inner = self
            .inner
            .with_all(&refs)
            .py(py)
            .map_err(|e| with_given_value(py, e, &nested))?;
        Ok(Self { inner })
    }

    /// The scenario as a dict of sections, every key explicit (what `from_dict` reads back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_dict(py, &self.inner.to_table())
    }

    /// The scenario as resolved (`summary.json`'s `scenario`), as a dict.
    fn resolved<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.inner.resolved_json())
    }

    /// The vehicle.
    #[getter]
    fn vehicle(&self) -> VehicleParams {
        VehicleParams {
            inner: self.inner.vehicle,
        }
    }

    /// The track.
    #[getter]
    fn track(&self) -> TrackParams {
        TrackParams {
            inner: self.inner.track,
        }
    }

    /// Speed, m/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }

    /// Distance of wheelset 1 from the sleeper at the start of its span, m.
    #[getter]
    fn first_wheel_offset(&self) -> f64 {
        self.inner.first_wheel_offset
    }

    /// The irregularity spectrum.
    #[getter]
    fn spectrum(&self) -> Spectrum {
        Spectrum::from_box(self.inner.spectrum.as_dyn(), self.inner.spectrum.key())
    }

    /// The output grid (`analysis.points`, `spacing`), Hz.
    fn grid_hz(&self, py: Python<'_>) -> Py<PyAny> {
        vec1(py, self.inner.grid())
    }

    /// Warnings about the scenario (e.g. wavelengths outside the spectrum's validity).
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    /// The coupled model of the scenario (its vehicle on its track, `analysis.model`).
    fn model(&self, py: Python<'_>) -> PyResult<CoupledModel> {
        let inner = py.detach(|| self.inner.model::<c64>()).py(py)?;
        Ok(CoupledModel { inner })
    }

    /// `railvib run`: the PSDs of every response on the output grid and their σ by Filon
    /// quadrature, band σ and ride indices; in parallel when `parallel` (bit-identical to
    /// serial). The GIL is released while it runs.
    #[pyo3(signature = (parallel=true))]
    fn run(&self, py: Python<'_>, parallel: bool) -> PyResult<RunResult> {
        let r = py
            .detach(|| self.inner.run::<c64>(parallel, &|_, _| {}))
            .py(py)?;
        RunResult::new(py, &r)
    }

    /// `railvib track`: the propagation constants and point receptances of the scenario's
    /// track (uniform or `[track.pattern]`) on the output grid.
    fn track_tables(&self, py: Python<'_>) -> PyResult<TrackTables> {
        let t = py.detach(|| self.inner.track_tables::<c64>()).py(py)?;
        TrackTables::new(py, &t)
    }

    /// `railvib profile`: sample `index` of the scenario's irregularity over `length` m
    /// (spacing `spacing` m, default a quarter of the shortest wavelength of the band) for
    /// `seed`. Returns `(x, z)` in m.
    #[pyo3(signature = (length, spacing=None, seed=1, index=0))]
    fn profile(
        &self,
        py: Python<'_>,
        length: f64,
        spacing: Option<f64>,
        seed: u64,
        index: u64,
    ) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let p = py
            .detach(|| self.inner.profile(length, spacing, seed, index))
            .py(py)?;
        Ok((vec1(py, p.x), vec1(py, p.z)))
    }

    /// `railvib simulate`: Monte Carlo samples in the time domain beside PEM (`[simulation]`;
    /// the track needs `damping = "viscous"`). The GIL is released while it runs.
    #[pyo3(signature = (parallel=true))]
    fn simulate(&self, py: Python<'_>, parallel: bool) -> PyResult<crate::simulate::Simulation> {
        let r = py
            .detach(|| self.inner.simulate(parallel, &|_, _| {}))
            .py(py)?;
        crate::simulate::Simulation::new(py, &r)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(source={:?}, speed={} m/s, spectrum={:?})",
            self.inner.source,
            self.inner.speed,
            self.inner.spectrum.key()
        )
    }
}

/// The result of [`Scenario::run`]: NumPy arrays and dicts.
#[pyclass(module = "railvib._railvib", frozen)]
pub struct RunResult {
    /// The output grid, Hz, shape `(n,)`.
    #[pyo3(get)]
    pub f_hz: Py<PyAny>,
    /// The output grid, rad/s, shape `(n,)`.
    #[pyo3(get)]
    pub omega: Py<PyAny>,
    /// One-sided PSD per Hz of every response on `f_hz` (`S(f) = 2π S(ω)`), by name
    /// (`car_body_acceleration`, …, `wheel1_force`, …, `rail1_displacement`, …): dict of
    /// arrays of shape `(n,)`, units `psd_units_per_hz`.
    #[pyo3(get)]
    pub psd_per_hz: Py<PyAny>,
    /// The unit of each PSD, by name (e.g. `(m/s^2)^2/Hz`).
    #[pyo3(get)]
    pub psd_units_per_hz: Py<PyAny>,
    /// σ of every response over the analysis band by Filon quadrature, by key with unit
    /// (`car_body_acceleration_m_s2`, `wheel1_force_n`, …, as `summary.json`).
    #[pyo3(get)]
    pub sigma: Py<PyAny>,
    /// The estimated absolute error of each σ, same keys and units.
    #[pyo3(get)]
    pub sigma_error: Py<PyAny>,
    /// Per extra band of `analysis.bands`: a dict `f_lo_hz`, `f_hi_hz`,
    /// `car_body_acceleration_m_s2`, `bogie1_acceleration_m_s2`, `wheel1_force_n`.
    #[pyo3(get)]
    pub band_sigma: Py<PyAny>,
    /// Ride indices and force statistics: `sperling_wz`, `iso2631_wk_rms_m_s2`,
    /// `third_octave_centre_hz` and `third_octave_rms_m_s2` (arrays), `wheel_rail_forces`
    /// (a dict per wheel, as `summary.json`).
    #[pyo3(get)]
    pub indices: Py<PyAny>,
    /// Warnings about the run.
    #[pyo3(get)]
    pub warnings: Py<PyAny>,
    /// The solver plan, and why it was chosen.
    #[pyo3(get)]
    pub plan: String,
    /// The frequencies the planned kernel declined: a list of `(omega_rad_s, reason)`.
    #[pyo3(get)]
    pub fallbacks: Py<PyAny>,
    /// Whether every σ estimate is within `analysis.sigma_tolerance`.
    #[pyo3(get)]
    pub converged: bool,
    /// The largest estimated relative error of any σ, band σ or index.
    #[pyo3(get)]
    pub max_relative_error: f64,
    /// The number of frequencies the quadrature solved.
    #[pyo3(get)]
    pub solves: usize,
    /// `summary.json` as a dict.
    #[pyo3(get)]
    pub summary: Py<PyAny>,
    /// The crate's result, for `write`.
    inner: railvib::study::RunResult,
}

impl RunResult {
    fn new(py: Python<'_>, r: &railvib::study::RunResult) -> PyResult<Self> {
        let names = run_responses();
        let psd = PyDict::new(py);
        let units = PyDict::new(py);
        for ((_, name), p) in names.iter().zip(&r.psds) {
            psd.set_item(*name, vec1(py, p.per_hz()))?;
            units.set_item(*name, p.psd_unit(railvib::stats::PsdBasis::PerHz))?;
        }
        let sigma = PyDict::new(py);
        let sigma_error = PyDict::new(py);
        for (((_, name), s), e) in names
            .iter()
            .zip(&r.integrals.std)
            .zip(&r.integrals.std_error)
        {
            sigma.set_item(sigma_key(name), *s)?;
            sigma_error.set_item(sigma_key(name), *e)?;
        }
        let bands = PyList::empty(py);
        for ((&(lo, hi), s), e) in r
            .scenario
            .analysis
            .bands
            .iter()
            .zip(&r.integrals.bands)
            .zip(&r.integrals.bands_error)
        {
            let b = PyDict::new(py);
            b.set_item("f_lo_hz", lo)?;
            b.set_item("f_hi_hz", hi)?;
            b.set_item("car_body_acceleration_m_s2", s[0])?;
            b.set_item("bogie1_acceleration_m_s2", s[1])?;
            b.set_item("wheel1_force_n", s[2])?;
            // the estimated error of each, as summary.json's `bands[].error`
            let err = PyDict::new(py);
            err.set_item("car_body_acceleration_m_s2", e[0])?;
            err.set_item("bogie1_acceleration_m_s2", e[1])?;
            err.set_item("wheel1_force_n", e[2])?;
            b.set_item("error", err)?;
            bands.append(b)?;
        }
        let summary = from_json(py, &r.summary_json())?;
        let indices = PyDict::new(py);
        indices.set_item("sperling_wz", r.sperling_wz())?;
        indices.set_item("iso2631_wk_rms_m_s2", r.iso2631_wk_rms())?;
        let third = &r.integrals.third_octave;
        indices.set_item(
            "third_octave_centre_hz",
            vec1(py, third.iter().map(|b| b.centre_hz).collect()),
        )?;
        indices.set_item(
            "third_octave_rms_m_s2",
            vec1(py, third.iter().map(|b| b.rms).collect()),
        )?;
        indices.set_item("wheel_rail_forces", summary.get_item("wheel_rail_forces")?)?;
        let f_hz = r.psds.first().map(|p| p.f_hz()).unwrap_or_default();
        let omega = r.psds.first().map(|p| p.omega.clone()).unwrap_or_default();
        Ok(Self {
            f_hz: vec1(py, f_hz),
            omega: vec1(py, omega),
            psd_per_hz: psd.into_any().unbind(),
            psd_units_per_hz: units.into_any().unbind(),
            sigma: sigma.into_any().unbind(),
            sigma_error: sigma_error.into_any().unbind(),
            band_sigma: bands.into_any().unbind(),
            indices: indices.into_any().unbind(),
            warnings: r.warnings.clone().into_pyobject(py)?.into_any().unbind(),
            plan: r.plan.to_string(),
            fallbacks: fallbacks(py, &r.fallbacks)?,
            converged: r.integrals.converged,
            max_relative_error: r.integrals.max_relative_error,
            solves: r.integrals.solves,
            summary: summary.unbind(),
            inner: r.clone(),
        })
    }
}

#[pymethods]
impl RunResult {
    /// Writes the files of `railvib run` into the folder `dir` (created if missing):
    /// `summary.json`, `psd.csv` (per Hz) and the SVG pictures, all of them or, on any
    /// failure, none. A file that cannot be written raises `FileError` naming its path.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write(&dir)).py(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "RunResult(plan={:?}, converged={})",
            self.plan, self.converged
        )
    }
}

/// Fallbacks as a list of `(omega_rad_s, reason)`.
pub fn fallbacks(py: Python<'_>, f: &[railvib::coupled::Fallback]) -> PyResult<Py<PyAny>> {
    let v: Vec<(f64, String)> = f.iter().map(|f| (f.omega, f.reason.clone())).collect();
    Ok(v.into_pyobject(py)?.into_any().unbind())
}

/// The propagation constants and point receptances of a track (`railvib track`).
#[pyclass(module = "railvib._railvib", frozen, get_all)]
pub struct TrackTables {
    /// The frequencies, Hz, shape `(n,)`.
    pub f_hz: Py<PyAny>,
    /// The two propagation constants μ of smallest modulus per frequency (dimensionless,
    /// complex), shape `(n, 2)`.
    pub mu: Py<PyAny>,
    /// The point receptances of the rail, m/N (complex), shape `(n, p)`: at mid-span and over
    /// a sleeper, or at the positions asked for.
    pub receptance: Py<PyAny>,
    /// The name of each column of `receptance` (`mid_span`, `over_sleeper`, or `x1`, …).
    pub receptance_names: Vec<String>,
    /// Frequencies where another solver took over: a list of `(omega_rad_s, reason)`.
    pub fallbacks: Py<PyAny>,
}

impl TrackTables {
    pub fn new(py: Python<'_>, t: &railvib::paper::figures::TrackTables) -> PyResult<Self> {
        let n = t.propagation.len();
        let f: Vec<f64> = t.propagation.iter().map(|r| r[0]).collect();
        let mu = ndarray::Array2::from_shape_fn((n, 2), |(i, k)| {
            Complex64::new(t.propagation[i][1 + 2 * k], t.propagation[i][2 + 2 * k])
        });
        let p = t.receptance.first().map_or(0, |r| (r.len() - 1) / 2);
        let rec = ndarray::Array2::from_shape_fn((n, p), |(i, k)| {
            Complex64::new(t.receptance[i][1 + 2 * k], t.receptance[i][2 + 2 * k])
        });
        let names = t
            .receptance_header
            .iter()
            .skip(1)
            .step_by(2)
            .map(|h| h.trim_end_matches("_re").to_string())
            .collect();
        Ok(Self {
            f_hz: vec1(py, f),
            mu: mu.into_pyarray(py).into_any().unbind(),
            receptance: rec.into_pyarray(py).into_any().unbind(),
            receptance_names: names,
            fallbacks: fallbacks(py, &t.fallbacks)?,
        })
    }
}

#[pymethods]
impl TrackTables {
    fn __repr__(&self) -> String {
        format!("TrackTables(columns={:?})", self.receptance_names)
    }
}

/// The propagation constants and point receptances of the uniform track `track` on `f_hz`
/// (Hz, > 0), at mid-span and over a sleeper, or at `positions` (m, track coordinates).
#[pyfunction]
#[pyo3(signature = (f_hz, track=None, positions=None))]
pub fn track_tables(
    py: Python<'_>,
    f_hz: &Bound<'_, PyAny>,
    track: Option<&Bound<'_, PyAny>>,
    positions: Option<&Bound<'_, PyAny>>,
) -> PyResult<TrackTables> {
    let t = crate::params::track_of(py, track)?;
    let f = crate::arrays::f64_vec(py, "f_hz", f_hz)?;
    if let Some((i, &bad)) = f
        .iter()
        .enumerate()
        .find(|(_, &x)| !(x.is_finite() && x > 0.0))
    {
        return Err(crate::errors::parameter(
            py,
            "f_hz",
            bad.into_pyobject(py)?.into_any().unbind(),
            &format!("finite and > 0 Hz (entry {i})"),
        ));
    }
    let at = match positions {
        Some(p) if !p.is_none() => crate::arrays::f64_vec(py, "positions", p)?,
        _ => Vec::new(),
    };
    let tables = py
        .detach(|| railvib::paper::figures::track_tables::<c64>(&t, &f, &at))
        .py(py)?;
    TrackTables::new(py, &tables)
}
