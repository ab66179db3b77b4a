//! The model level: the vehicle coupled to a track, its transfer matrices, PEM responses and
//! PSDs.

use crate::arrays::{f64_vec, vec1};
use crate::errors::{parameter, IntoPy};
use crate::spectra::Spectrum;
use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use railvib::c64;
use railvib::coupled::{Response, TrackModel, OUTPUTS, WHEELS};

/// Frequencies per call of the crate between two checks for Ctrl-C (`check_signals`).
const CHUNK: usize = 4096;

/// The names of the output rows of a transfer matrix (`transfer(omega)[row]`): the ten
/// vehicle dofs (eq. 18a; displacement, m or rad), the four wheelset–rail forces (N, both
/// wheels) and the rail displacements under the four wheelsets (m).
pub const ROWS: [&str; OUTPUTS] = [
    "car_body_bounce",
    "car_body_pitch",
    "bogie1_bounce",
    "bogie1_pitch",
    "bogie2_bounce",
    "bogie2_pitch",
    "wheelset1_bounce",
    "wheelset2_bounce",
    "wheelset3_bounce",
    "wheelset4_bounce",
    "wheelset1_force",
    "wheelset2_force",
    "wheelset3_force",
    "wheelset4_force",
    "rail1_displacement",
    "rail2_displacement",
    "rail3_displacement",
    "rail4_displacement",
];

const RESPONSE_FORMS: &str = "a name of railvib.RESPONSES (e.g. \"car_body_acceleration\", \"wheel1_force\") or KIND:I with KIND one of displacement, velocity, acceleration (I a vehicle dof 0-9), wheelset_force, wheel_force, rail_displacement (I a wheelset 0-3)";

/// A response by name: those of a run (`car_body_acceleration`, `wheel1_force`, …) or
/// `kind:i` (`acceleration:3`, `wheel_force:0`, …).
pub fn response_of(py: Python<'_>, name: &str) -> PyResult<Response> {
    let bad = || {
        parameter(
            py,
            "responses",
            name.into_pyobject(py)
                .map(|s| s.into_any().unbind())
                .unwrap_or_else(|_| py.None()),
            RESPONSE_FORMS,
        )
    };
    if let Some((r, _)) = railvib::study::run_responses()
        .into_iter()
        .find(|(_, n)| *n == name)
    {
        return Ok(r);
    }
    let (kind, i) = name.split_once(':').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let r = match kind.trim() {
        "displacement" => Response::Displacement(i),
        "velocity" => Response::Velocity(i),
        "acceleration" => Response::Acceleration(i),
        "wheelset_force" => Response::WheelsetForce(i),
        "wheel_force" => Response::WheelForce(i),
        "rail_displacement" => Response::RailDisplacement(i),
        _ => return Err(bad()),
    };
    r.validate().map_err(|_| bad())?;
    Ok(r)
}

/// Responses from `None` (every response of a run) or a list of names.
fn responses_of(
    py: Python<'_>,
    names: Option<Vec<String>>,
) -> PyResult<(Vec<String>, Vec<Response>)> {
    match names {
        None => Ok(railvib::study::run_responses()
            .into_iter()
            .map(|(r, n)| (n.to_string(), r))
            .unzip()),
        Some(names) => {
            let rs = names
                .iter()
                .map(|n| response_of(py, n))
                .collect::<PyResult<Vec<_>>>()?;
            Ok((names, rs))
        }
    }
}

/// The vehicle (Table 1, 10 dofs) on a track: everything that does not depend on frequency.
/// Wheelset 1 stands `first_wheel_offset` m from the sleeper at the start of its span
/// (default: mid-span, `sleeper_spacing / 2`); `track_model` is `"symplectic"` (the infinite
/// periodic track, the paper's), `"fem"` (the finite clamped track with `fem_margin` m of rail
/// beyond the outer wheels) or `"rigid"`.
#[pyclass(module = "railvib._railvib", frozen)]
pub struct CoupledModel {
    pub inner: railvib::coupled::CoupledModel<c64>,
}

#[pymethods]
impl CoupledModel {
    #[new]
    #[pyo3(signature = (vehicle=None, track=None, first_wheel_offset=None, track_model="symplectic", fem_margin=20.0))]
    fn new(
        py: Python<'_>,
        vehicle: Option<&Bound<'_, PyAny>>,
        track: Option<&Bound<'_, PyAny>>,
        first_wheel_offset: Option<f64>,
        track_model: &str,
        fem_margin: f64,
    ) -> PyResult<Self> {
        let v = crate::params::vehicle_of(py, vehicle)?;
        let t = crate::params::track_of(py, track)?;
        let kind = match track_model {
            "symplectic" => TrackModel::Symplectic,
            "fem" => TrackModel::Fem { margin: fem_margin },
            "rigid" => TrackModel::Rigid,
            other => {
                return Err(parameter(
                    py,
                    "track_model",
                    other.into_pyobject(py)?.into_any().unbind(),
                    "one of \"symplectic\", \"fem\", \"rigid\"",
                ))
            }
        };
        let x0 = first_wheel_offset.unwrap_or(0.5 * t.sleeper_spacing);
        let inner = py
            .detach(|| {
                railvib::coupled::CoupledModel::<c64>::new(&v, &t, x0)?.with_track_model(kind)
            })
            .py(py)?;
        Ok(Self { inner })
    }

    /// The plan that solves the rail at every frequency (which solver, and why).
    #[getter]
    fn plan(&self) -> String {
        self.inner.plan().to_string()
    }

    /// The track coordinates of the four contact points, m.
    #[getter]
    fn wheel_positions(&self) -> [f64; WHEELS] {
        self.inner.wheel_positions()
    }

    /// The time lags `t_j = d_j / V` of the four wheelsets behind wheelset 1 at `speed` (m/s), s.
    fn lags(&self, py: Python<'_>, speed: f64) -> PyResult<[f64; WHEELS]> {
        positive(py, "speed", speed)?;
        Ok(self.inner.lags(speed))
    }

    /// The transfer matrices `H(ω)` at the angular frequencies `omega` (rad/s, > 0, any
    /// order): complex, shape `(18, 4, n)` — output rows (`railvib.TRANSFER_ROWS`: the ten
    /// vehicle dof displacements in m or rad, the four wheelset–rail forces in N, the rail
    /// displacements under the four wheelsets in m) by the four wheels' irregularity inputs
    /// (per m) by frequency. In parallel when `parallel`; the GIL is released.
    #[pyo3(signature = (omega, parallel=true))]
    fn transfer(
        &self,
        py: Python<'_>,
        omega: &Bound<'_, PyAny>,
        parallel: bool,
    ) -> PyResult<Py<PyAny>> {
        let w = f64_vec(py, "omega", omega)?;
        let n = w.len();
        let mut h = ndarray::Array3::<Complex64>::zeros((OUTPUTS, WHEELS, n));
        for (start, part) in chunks(&w) {
            let ts = py
                .detach(|| {
                    railvib::coupled::sweep::map(part, parallel, |&om| self.inner.transfer(om))
                        .into_iter()
                        .collect::<railvib::Result<Vec<_>>>()
                })
                .py(py)?;
            for (k, t) in ts.iter().enumerate() {
                for r in 0..OUTPUTS {
                    for c in 0..WHEELS {
                        h[[r, c, start + k]] = t.h[[r, c]];
                    }
                }
            }
            py.check_signals()?;
        }
        Ok(h.into_pyarray(py).into_any().unbind())
    }

    /// The rail receptance `G(ω)` between the four contact points at `omega` (rad/s, > 0), m/N:
    /// complex, shape `(4, 4, n)`.
    fn rail_receptance(&self, py: Python<'_>, omega: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let w = f64_vec(py, "omega", omega)?;
        let mut g = ndarray::Array3::<Complex64>::zeros((WHEELS, WHEELS, w.len()));
        for (k, &om) in w.iter().enumerate() {
            let gk = py.detach(|| self.inner.rail_receptance(om)).py(py)?;
            for i in 0..WHEELS {
                for j in 0..WHEELS {
                    g[[i, j, k]] = gk[[i, j]];
                }
            }
        }
        Ok(g.into_pyarray(py).into_any().unbind())
    }

    /// The complex responses `ỹ = H(ω) r̃` of every output row to the pseudo excitation
    /// `pseudo` (the four wheels' complex irregularity amplitudes, m; shape `(4,)` for every
    /// frequency or `(n, 4)`) at `omega` (rad/s, > 0, shape `(n,)`): complex, shape `(18, n)`
    /// (rows as `transfer`). PEM's one load case per frequency (eq. 6).
    fn pseudo_response(
        &self,
        py: Python<'_>,
        omega: &Bound<'_, PyAny>,
        pseudo: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let w = f64_vec(py, "omega", omega)?;
        let n = w.len();
        let np = py.import("numpy")?;
        let p = np
            .call_method1("asarray", (pseudo, "complex128"))
            .map_err(|_| {
                parameter(
                    py,
                    "pseudo",
                    pseudo.clone().unbind(),
                    "an array-like of complex numbers",
                )
            })?;
        let p = np.call_method1("atleast_2d", (p,))?;
        let shape: Vec<usize> = p.getattr("shape")?.extract()?;
        if !(shape.len() == 2 && shape[1] == WHEELS && (shape[0] == 1 || shape[0] == n)) {
            return Err(parameter(
                py,
                "pseudo",
                p.getattr("shape")?.unbind(),
                "of shape (4,) or (n, 4), n the number of frequencies",
            ));
        }
        let p = np.call_method1("ascontiguousarray", (p,))?;
        let p = p.cast::<PyArray2<Complex64>>()?.readonly();
        let p = p.as_array();
        let mut y = ndarray::Array2::<Complex64>::zeros((OUTPUTS, n));
        for (k, &om) in w.iter().enumerate() {
            let row = p.row(if shape[0] == 1 { 0 } else { k });
            let pk: [c64; WHEELS] = std::array::from_fn(|j| row[j]);
            let r = py.detach(|| self.inner.pseudo_response(om, &pk)).py(py)?;
            for (i, v) in r.y.iter().enumerate() {
                y[[i, k]] = *v;
            }
        }
        Ok(y.into_pyarray(py).into_any().unbind())
    }

    /// One-sided PSDs of `responses` (names, default every response of a run) on `f_hz` (Hz,
    /// > 0, ascending) at `speed` (m/s) under the irregularity `spectrum`, by PEM (eqs 9, 29);
    /// in parallel when `parallel` (bit-identical to serial). The GIL is released while it
    /// runs (one call of the crate: `railvib::coupled::sweep::psds`).
    #[pyo3(signature = (spectrum, speed, f_hz, responses=None, parallel=true))]
    fn psd(
        &self,
        py: Python<'_>,
        spectrum: &Spectrum,
        speed: f64,
        f_hz: &Bound<'_, PyAny>,
        responses: Option<Vec<String>>,
        parallel: bool,
    ) -> PyResult<PsdResult> {
        let f = f64_vec(py, "f_hz", f_hz)?;
        let (names, resp) = responses_of(py, responses)?;
        let spec = spectrum.inner.as_ref();
        let s = py
            .detach(|| {
                railvib::coupled::sweep::psds(
                    &self.inner,
                    spec,
                    speed,
                    &f,
                    &resp,
                    parallel,
                    &|_, _| {},
                )
            })
            .py(py)?;
        PsdResult::new(py, f, names, s)
    }

    fn __repr__(&self) -> String {
        format!("CoupledModel(plan={:?})", self.inner.plan().to_string())
    }
}

/// Blocks of at most [`CHUNK`] values with their first index.
fn chunks(v: &[f64]) -> impl Iterator<Item = (usize, &[f64])> {
    v.chunks(CHUNK).enumerate().map(|(i, c)| (i * CHUNK, c))
}

fn positive(py: Python<'_>, name: &str, v: f64) -> PyResult<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(parameter(
            py,
            name,
            v.into_pyobject(py)?.into_any().unbind(),
            "finite and > 0",
        ))
    }
}

/// PSDs of named responses on a grid ([`CoupledModel::psd`]): the crate's result, the PSDs
/// per rad/s moved into NumPy arrays (no copy), the rest made on access.
#[pyclass(module = "railvib._railvib", frozen)]
pub struct PsdResult {
    f_hz: Vec<f64>,
    omega: Vec<f64>,
    names: Vec<String>,
    units: Vec<String>,
    per_rad_s: Py<PyDict>,
    plan: String,
    fallbacks: Vec<railvib::coupled::Fallback>,
}

impl PsdResult {
    fn new(
        py: Python<'_>,
        f: Vec<f64>,
        names: Vec<String>,
        sweep: railvib::coupled::PsdSweep,
    ) -> PyResult<Self> {
        let omega = sweep.psds.first().map(|p| p.omega.clone());
        let per_rad_s = PyDict::new(py);
        let mut units = Vec::with_capacity(names.len());
        for (name, p) in names.iter().zip(sweep.psds) {
            units.push(p.unit);
            per_rad_s.set_item(name, vec1(py, p.values))?;
        }
        Ok(Self {
            f_hz: f,
            omega: omega.unwrap_or_default(),
            names,
            units,
            per_rad_s: per_rad_s.unbind(),
            plan: sweep.plan.to_string(),
            fallbacks: sweep.fallbacks,
        })
    }

    /// A dict by response name of `value(psd)`, each PSD read back from its array.
    fn by_name<'py, T: pyo3::IntoPyObject<'py>>(
        &self,
        py: Python<'py>,
        value: impl Fn(&railvib::stats::Psd) -> T,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let arrays = self.per_rad_s.bind(py);
        for (name, unit) in self.names.iter().zip(&self.units) {
            let values = crate::arrays::f64_vec(py, name, &arrays.as_any().get_item(name)?)?;
            let p = railvib::stats::Psd {
                name: name.clone(),
                unit: unit.clone(),
                omega: self.omega.clone(),
                values,
            };
            d.set_item(name, value(&p))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PsdResult {
    /// The frequencies, Hz, shape `(n,)`.
    #[getter]
    fn f_hz(&self, py: Python<'_>) -> Py<PyAny> {
        vec1(py, self.f_hz.clone())
    }

    /// The frequencies, rad/s, shape `(n,)`.
    #[getter]
    fn omega(&self, py: Python<'_>) -> Py<PyAny> {
        vec1(py, self.omega.clone())
    }

    /// One-sided PSD per rad/s of each response, by name: arrays of shape `(n,)`,
    /// `σ² = ∫ S(ω) dω` (the result's own arrays: the same objects at every access).
    #[getter]
    fn psd_per_rad_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.per_rad_s.bind(py).clone()
    }

    /// The same per Hz, `S(f) = 2π S(ω)` (new arrays at each access).
    #[getter]
    fn psd_per_hz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.by_name(py, |p| vec1(py, p.per_hz()))
    }

    /// The unit of each response (`m/s^2`, `N`, `m`, …), by name.
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, unit) in self.names.iter().zip(&self.units) {
            d.set_item(name, unit)?;
        }
        Ok(d)
    }

    /// σ of each response over the grid by the trapezoidal rule, by name (the response's unit).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.by_name(py, railvib::stats::Psd::std)
    }

    /// The solver plan.
    #[getter]
    fn plan(&self) -> String {
        self.plan.clone()
    }

    /// The frequencies the planned kernel declined: a list of `(omega_rad_s, reason)`.
    #[getter]
    fn fallbacks(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        crate::scenario::fallbacks(py, &self.fallbacks)
    }

    fn __repr__(&self) -> String {
        format!("PsdResult(responses={:?})", self.names)
    }
}
