//! `railvib._railvib`: the Python extension of railvib (PyO3, rust-numpy). Every number is
//! the crate's: this module converts arguments and results, maps `railvib::Error` to Python
//! exceptions (`railvib._errors`) and releases the GIL around the crate's computations.
#![warn(missing_docs)]

mod arrays;
mod convert;
mod errors;
mod model;
mod params;
mod scenario;
mod simulate;
mod spectra;
mod sweep;

use pyo3::prelude::*;

/// The crate's names of the responses of a run, in the order of `psd.csv`'s columns.
fn responses() -> Vec<&'static str> {
    railvib::study::run_responses()
        .into_iter()
        .map(|(_, n)| n)
        .collect()
}

/// The extension module.
#[pymodule]
fn _railvib(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RESPONSES", responses())?;
    m.add("TRANSFER_ROWS", model::ROWS.to_vec())?;
    m.add("SIMULATED", railvib::time::SIMULATED.to_vec())?;
    m.add_class::<params::VehicleParams>()?;
    m.add_class::<params::TrackParams>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<scenario::RunResult>()?;
    m.add_class::<scenario::TrackTables>()?;
    m.add_class::<model::CoupledModel>()?;
    m.add_class::<model::PsdResult>()?;
    m.add_class::<spectra::Spectrum>()?;
    m.add_class::<simulate::Simulation>()?;
    m.add_class::<sweep::SweepTable>()?;
    m.add_function(wrap_pyfunction!(scenario::track_tables, m)?)?;
    m.add_function(wrap_pyfunction!(spectra::profile_sample, m)?)?;
    m.add_function(wrap_pyfunction!(spectra::profile_samples, m)?)?;
    m.add_function(wrap_pyfunction!(spectra::mean_square, m)?)?;
    m.add_function(wrap_pyfunction!(spectra::welch, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    Ok(())
}
