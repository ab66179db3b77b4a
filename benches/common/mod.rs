//! The workloads of `benches/core.rs` and the `bench_report` example, shared so both time the
//! same work (included by each with `#[path]`).
#![allow(dead_code)]

use ndarray::Array2;
use railvib::coupled::{CoupledModel, Response, TrackModel, OUTPUTS};
use railvib::error::Result;
use railvib::scalar::c64;
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;

/// The paper's model (c64, wheelset 1 at mid-span) on the track `track`.
///
/// # Errors
/// As `CoupledModel::new`.
pub fn paper_model(track: &TrackParams) -> Result<CoupledModel<c64>> {
    CoupledModel::new(
        &VehicleParams::default(),
        track,
        0.5 * track.sleeper_spacing,
    )
}

/// The paper's model solved by LAPACK only (the general path).
///
/// # Errors
/// As `CoupledModel::new`.
pub fn lapack_model(track: &TrackParams) -> Result<CoupledModel<c64>> {
    paper_model(track)?.with_solver(railvib::coupled::SolverChoice::Lapack)
}

/// The same model on the FEM track with `margin` m.
///
/// # Errors
/// As `CoupledModel::with_track_model`.
pub fn fem_model(margin: f64) -> Result<CoupledModel<c64>> {
    paper_model(&TrackParams::default())?.with_track_model(TrackModel::Fem { margin })
}

/// All 18 auto-PSDs at one frequency by the model's plan (the full coupled solve of every
/// response, and PEM).
///
/// # Errors
/// As `CoupledModel::transfer_array`.
pub fn all_responses(
    m: &CoupledModel<c64>,
    omega: f64,
    lags: &[f64; 4],
    s: f64,
) -> Result<[f64; OUTPUTS]> {
    let h = m.transfer_array(omega)?.h;
    let p: [c64; 4] = railvib::pem::pseudo_excitation_array(omega, lags, s);
    Ok(std::array::from_fn(|r| {
        railvib::pem::auto_psd_row(&h[r], &p)
    }))
}

/// The same 18 auto-PSDs as [`all_responses`] by PEM's one load case
/// (`CoupledModel::pseudo_response`: the contact system solved for the pseudo excitation
/// alone), what every PSD sweep runs per frequency.
///
/// # Errors
/// As `CoupledModel::pseudo_response`.
pub fn one_load_case(
    m: &CoupledModel<c64>,
    omega: f64,
    lags: &[f64; 4],
    s: f64,
) -> Result<[f64; OUTPUTS]> {
    let p: [c64; 4] = railvib::pem::pseudo_excitation_array(omega, lags, s);
    let y = m.pseudo_response(omega, &p)?.y;
    Ok(std::array::from_fn(|r| y[r].norm_sqr()))
}

/// All 18 auto-PSDs at one frequency by a general-path transfer (receptance, 26×26 or FEM).
pub fn pem_all(h: &Array2<c64>, omega: f64, lags: &[f64; 4], s: f64) -> Vec<f64> {
    let p = railvib::pem::pseudo_excitation::<c64>(omega, lags, &[1.0; 4], s);
    railvib::pem::pem_auto_psd(h, &p)
}

/// The same auto-PSDs by the direct `H* S_in Hᵀ` (eq. 4), diagonal taken.
pub fn direct_all(h: &Array2<c64>, omega: f64, lags: &[f64; 4], s: f64) -> Vec<f64> {
    let s_in = railvib::pem::input_psd_matrix::<c64>(omega, lags, &[1.0; 4], s);
    let m = railvib::pem::direct_psd_matrix(h, &s_in);
    (0..m.nrows()).map(|i| m[[i, i]].re).collect()
}

/// A full PSD sweep of every response on `f_hz` through `railvib::coupled::sweep::psds` (the
/// planned path and PEM); returns the σ of the car-body acceleration (to keep the work alive).
///
/// # Errors
/// As `railvib::coupled::sweep::psds`.
pub fn sweep(model: &CoupledModel<c64>, f_hz: &[f64], parallel: bool) -> Result<f64> {
    let speed = 100.0 / 3.6;
    let resp: Vec<Response> = railvib::study::run_responses()
        .into_iter()
        .map(|r| r.0)
        .collect();
    let p = railvib::coupled::sweep::psds(
        model,
        &railvib::irregularity::PaperComposite::new(),
        speed,
        f_hz,
        &resp,
        parallel,
        &|_, _| {},
    )?;
    Ok(p.psds[0].std())
}

/// A sweep of eight cases (the paper's scenario at 60–200 km/h, each a run's σ quadrature)
/// through `railvib::study::Sweep::run`, in parallel over cases when `parallel`; returns the
/// number of rows.
///
/// # Errors
/// As `railvib::study::Sweep::run`.
pub fn case_sweep(parallel: bool) -> Result<usize> {
    let sweep = railvib::study::Sweep::new(
        &railvib::study::Scenario::paper(),
        &["excitation.speed_kmh=60:200:20".to_string()],
    )?;
    Ok(sweep.run::<c64>(parallel, &|_, _| {})?.rows.len())
}

/// The machine's own two-core scaling: `n` coupled frequencies (every response, PEM's one load
/// case, as sweeps run them) on one thread, against the same work split between two threads
/// that share nothing but the model.
/// Returns (one thread, two threads) in seconds: what a parallel sweep could reach here.
pub fn two_threads(m: &CoupledModel<c64>, n: usize) -> (f64, f64) {
    let lags = m.lags(100.0 / 3.6);
    let work = |k0: usize, step: usize| {
        let mut acc = 0.0;
        for k in (k0..n).step_by(step) {
            let w = 2.0 * std::f64::consts::PI * (0.5 + k as f64 * 0.1);
            acc += one_load_case(m, w, &lags, 1e-9).map_or(0.0, |r| r[0]);
        }
        acc
    };
    let t = std::time::Instant::now();
    std::hint::black_box(work(0, 1));
    let one = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    std::thread::scope(|s| {
        let h = s.spawn(|| work(1, 2));
        std::hint::black_box(work(0, 2));
        std::hint::black_box(h.join().ok());
    });
    (one, t.elapsed().as_secs_f64())
}
