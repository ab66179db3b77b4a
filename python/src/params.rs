//! Vehicle and track parameters (Tables 1 and 2), read by the crate's scenario reader.

use crate::convert::{serde_dict, table};
use crate::errors::{parameter, with_given_value, IntoPy};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use railvib::study::Scenario;
use railvib::track::TrackParams as RsTrack;
use railvib::vehicle::VehicleParams as RsVehicle;
use std::path::Path;

/// A scenario read from the sections `sections` (a dict per section), as the crate reads a
/// file; a `ParameterError` carries the value given for its key.
pub fn scenario_of_sections(
    py: Python<'_>,
    sections: &Bound<'_, PyDict>,
    source: &str,
    base_dir: &Path,
) -> PyResult<Scenario> {
    let t = table(py, "", sections)?;
    let text = toml::to_string(&t).map_err(|e| {
        parameter(
            py,
            "-",
            pyo3::types::PyString::new(py, &e.to_string())
                .into_any()
                .unbind(),
            "a dict TOML can hold (sections of keys)",
        )
    })?;
    Scenario::from_toml_str(&text, source, base_dir)
        .py(py)
        .map_err(|e| with_given_value(py, e, sections))
}

fn section<'py>(
    py: Python<'py>,
    name: &str,
    values: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(name, values.map_or_else(|| PyDict::new(py), Bound::clone))?;
    Ok(d)
}

/// The vehicle of Table 1 (SI units: kg, kg m², N/m, N s/m, m, m/N^(2/3), m/s²): every key
/// optional, defaulting to the paper's value; unknown keys and values out of range are refused
/// (`ParameterError` naming `vehicle.<key>`, its value and the allowed range).
///
/// Keys: `car_body_mass`, `car_body_pitch_inertia`, `bogie_mass`, `bogie_pitch_inertia`,
/// `wheelset_mass`, `secondary_stiffness`, `secondary_damping`, `primary_stiffness`,
/// `primary_damping`, `half_bogie_spacing`, `half_wheelbase`, `contact_constant`, `gravity`
/// (per bogie / per wheelset, as the scenario file's `[vehicle]`).
#[pyclass(module = "railvib._railvib", frozen)]
#[derive(Clone)]
pub struct VehicleParams {
    pub inner: RsVehicle,
}

#[pymethods]
impl VehicleParams {
    /// `VehicleParams(**keys)` or `VehicleParams({...})`.
    #[new]
    #[pyo3(signature = (values=None, **kwargs))]
    fn new(
        py: Python<'_>,
        values: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let merged = merge(py, values, kwargs)?;
        let sc = scenario_of_sections(
            py,
            &section(py, "vehicle", Some(&merged))?,
            "<VehicleParams>",
            Path::new("."),
        )?;
        Ok(Self { inner: sc.vehicle })
    }

    /// Every key and its value (SI units), as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        serde_dict(py, &self.inner)
    }

    /// The static load of one wheel on its rail (its share of the vehicle's weight), N.
    fn static_wheel_load(&self) -> f64 {
        self.inner.static_wheel_load()
    }

    /// The distances of wheelsets 1–4 behind wheelset 1, m: `[0, 2 l_t, 2 l_c, 2 l_c + 2 l_t]`.
    fn wheel_distances(&self) -> [f64; 4] {
        self.inner.wheel_distances()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.to_dict(py)?
            .get_item(key)?
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(key.to_string()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("VehicleParams({})", self.to_dict(py)?.repr()?))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
}

/// The track of Table 2 (SI units: kg/m, N m², kg, N/m, m, rad, Hz): every key optional,
/// defaulting to the paper's value; unknown keys and values out of range are refused
/// (`ParameterError` naming `track.<key>`).
///
/// Keys as the scenario file's `[track]` (`rail_mass_per_length`, `rail_bending_stiffness`,
/// `sleeper_mass`, `ballast_mass`, `railpad_stiffness`, `ballast_stiffness`,
/// `subgrade_stiffness`, `sleeper_spacing`, `loss_angle`, `elements_per_span`, `rail_model`,
/// `rail_shear_stiffness`, `rail_rotary_inertia`, `rail_element`, `damping`,
/// `damping_reference_hz`), but not `first_wheel_offset` or `pattern`, which belong to a
/// model or scenario.
#[pyclass(module = "railvib._railvib", frozen)]
#[derive(Clone)]
pub struct TrackParams {
    pub inner: RsTrack,
}

#[pymethods]
impl TrackParams {
    /// `TrackParams(**keys)` or `TrackParams({...})`.
    #[new]
    #[pyo3(signature = (values=None, **kwargs))]
    fn new(
        py: Python<'_>,
        values: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let merged = merge(py, values, kwargs)?;
        for key in ["first_wheel_offset", "pattern"] {
            if let Some(v) = merged.get_item(key)? {
                return Err(parameter(
                    py,
                    &format!("track.{key}"),
                    v.unbind(),
                    "given to CoupledModel or a Scenario: it is a key of a scenario's [track], not a track parameter",
                ));
            }
        }
        let sc = scenario_of_sections(
            py,
            &section(py, "track", Some(&merged))?,
            "<TrackParams>",
            Path::new("."),
        )?;
        Ok(Self { inner: sc.track })
    }

    /// Every key and its value (SI units), as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        serde_dict(py, &self.inner)
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.to_dict(py)?
            .get_item(key)?
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(key.to_string()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("TrackParams({})", self.to_dict(py)?.repr()?))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
}

/// A positional dict and keyword arguments as one dict (a key given twice refused).
fn merge<'py>(
    py: Python<'py>,
    values: Option<&Bound<'py, PyDict>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = match values {
        Some(d) => d.copy()?,
        None => PyDict::new(py),
    };
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            if out.contains(&k)? {
                let key: String = k.extract()?;
                return Err(parameter(
                    py,
                    &key,
                    v.unbind(),
                    "given once (in the dict or as a keyword, not both)",
                ));
            }
            out.set_item(k, v)?;
        }
    }
    Ok(out)
}

/// Vehicle parameters from `None` (the paper's), a `VehicleParams` or a dict.
pub fn vehicle_of(py: Python<'_>, v: Option<&Bound<'_, PyAny>>) -> PyResult<RsVehicle> {
    match v {
        None => Ok(RsVehicle::default()),
        Some(v) if v.is_none() => Ok(RsVehicle::default()),
        Some(v) => {
            if let Ok(p) = v.cast::<VehicleParams>() {
                return Ok(p.get().inner);
            }
            let d = v.cast::<PyDict>().map_err(|_| {
                parameter(
                    py,
                    "vehicle",
                    v.clone().unbind(),
                    "a VehicleParams or a dict",
                )
            })?;
            Ok(VehicleParams::new(py, Some(d), None)?.inner)
        }
    }
}

/// Track parameters from `None` (the paper's), a `TrackParams` or a dict.
pub fn track_of(py: Python<'_>, v: Option<&Bound<'_, PyAny>>) -> PyResult<RsTrack> {
    match v {
        None => Ok(RsTrack::default()),
        Some(v) if v.is_none() => Ok(RsTrack::default()),
        Some(v) => {
            if let Ok(p) = v.cast::<TrackParams>() {
                return Ok(p.get().inner);
            }
            let d = v.cast::<PyDict>().map_err(|_| {
                parameter(py, "track", v.clone().unbind(), "a TrackParams or a dict")
            })?;
            Ok(TrackParams::new(py, Some(d), None)?.inner)
        }
    }
}
