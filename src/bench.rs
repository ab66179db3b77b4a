//! The measurements of `benches/core.rs` and the `bench_report` example, as library calls so
//! both time the same work.

use crate::coupled::{CoupledModel, Response, TrackModel, OUTPUTS};
use crate::error::Result;
use crate::fast::FastCoupled;
use crate::scalar::c64;
use crate::track::TrackParams;
use crate::vehicle::VehicleParams;
use ndarray::Array2;

/// The paper's model (c64, wheelset 1 at mid-span) on the track `track`.
///
/// # Errors
/// As [`CoupledModel::new`].
pub fn paper_model(track: &TrackParams) -> Result<CoupledModel<c64>> {
    CoupledModel::new(
        &VehicleParams::default(),
        track,
        0.5 * track.sleeper_spacing,
    )
}

/// The same model on the FEM track with `margin` m.
///
/// # Errors
/// As [`CoupledModel::with_track_model`].
pub fn fem_model(margin: f64) -> Result<CoupledModel<c64>> {
    paper_model(&TrackParams::default())?.with_track_model(TrackModel::Fem { margin })
}

/// All 18 auto-PSDs at one frequency by the fast path (the full coupled solve of every response).
///
/// # Errors
/// As [`FastCoupled::auto_psd_into`].
pub fn fast_all_responses(
    f: &FastCoupled<c64>,
    omega: f64,
    lags: &[f64; 4],
    s: f64,
) -> Result<[f64; OUTPUTS]> {
    let mut out = [0.0; OUTPUTS];
    f.auto_psd_into(omega, lags, s, &mut out)?;
    Ok(out)
}

/// All 18 auto-PSDs at one frequency by a general-path transfer (receptance, 26×26 or FEM).
pub fn pem_all(h: &Array2<c64>, omega: f64, lags: &[f64; 4], s: f64) -> Vec<f64> {
    let p = crate::pem::pseudo_excitation::<c64>(omega, lags, &[1.0; 4], s);
    crate::pem::pem_auto_psd(h, &p)
}

/// The same auto-PSDs by the direct `H* S_in Hᵀ` (eq. 4), diagonal taken.
pub fn direct_all(h: &Array2<c64>, omega: f64, lags: &[f64; 4], s: f64) -> Vec<f64> {
    let s_in = crate::pem::input_psd_matrix::<c64>(omega, lags, &[1.0; 4], s);
    let m = crate::pem::direct_psd_matrix(h, &s_in);
    (0..m.nrows()).map(|i| m[[i, i]].re).collect()
}

/// A full PSD sweep of every response on `f_hz` through [`crate::parallel::psds`] (fast path
/// and PEM); returns the σ of the car-body acceleration (to keep the work alive).
///
/// # Errors
/// As [`crate::parallel::psds`].
pub fn sweep(model: &CoupledModel<c64>, f_hz: &[f64], parallel: bool) -> Result<f64> {
    let speed = 100.0 / 3.6;
    let resp: Vec<Response> = crate::scenario::run_responses()
        .into_iter()
        .map(|r| r.0)
        .collect();
    let p = crate::parallel::psds(
        model,
        &crate::irregularity::PaperComposite::new(),
        speed,
        f_hz,
        &resp,
        parallel,
        &|_, _| {},
    )?;
    Ok(p[0].std())
}
