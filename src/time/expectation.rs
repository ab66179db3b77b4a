//! What a Monte Carlo run estimates, exactly: PEM on the discretised system.
//!
//! # The Newmark recurrence's transfer function
//! The average-acceleration rule is the trapezoidal rule on the first-order form. Driven by
//! `f_n = F zⁿ` (`z = e^{iωh}`), its steady state `u_n = U zⁿ` solves
//! ```text
//!   (s̃² M + s̃ C + K) U = F,   v = s̃ u,   a = s̃² u,   s̃ = (2/h)(z − 1)/(z + 1) = i ω̃,
//!   ω̃ = (2/h) tan(ωh/2)                                   (newmark_frequency)
//! ```
//! so the recurrence responds to a sampled sinusoid of frequency `ω` as the continuous system
//! does at `ω̃ > ω` — its period error `(ωh)²/12` — with velocities and accelerations scaled by
//! `ω̃` and `ω̃²`, while the input, sampled at the steps, keeps its true frequency and lags.
//!
//! # The profile's lines
//! Every sample's profile is a sum of lines `Ω_k = k ΔΩ` with weights `w_k`
//! ([`crate::profile`]), periodic over the simulated length. Averaged over the random phases,
//! the mean square of a response over any record is then, in the steady state,
//! ```text
//!   E[ȳ²] = Σ_k w_k S_r(Ω_k) ΔΩ · |Σ_j H_rj(ω̃_k) e^{−iω_k t_j}|² · p_r(ω̃_k),   ω_k = Ω_k V,
//! ```
//! `p_r` the response's PSD factor (`ω⁴` for an acceleration). The same sum with `ω` for `ω̃` is
//! the profile's share alone (the midpoint rule of PEM's integral on the lines); PEM's integral
//! itself has neither. The differences are the run's discretisation biases: of the time step,
//! and of the profile's resolution. What they leave out: the transient from rest that the
//! warm-up does not remove, and (for the comparison with PEM on the infinite track) the finite
//! track's ends.

use crate::coupled::{CoupledModel, Response, VehicleTrackModel};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::scalar::{to_f64, Field};
use num_complex::Complex64;

use super::{MonteCarlo, SIMULATED_RESPONSES};

/// `ω̃ = (2/h) tan(ωh/2)`: the frequency at which the continuous system responds as the Newmark
/// (average acceleration) recurrence with step `h` (s) does to a sampled sinusoid of angular
/// frequency `omega` (rad/s); see the module documentation. Defined for `ωh < π`.
pub fn newmark_frequency(omega: f64, h: f64) -> f64 {
    2.0 / h * (0.5 * omega * h).tan()
}

/// The mean squares a Monte Carlo run estimates, per response of [`super::SIMULATED`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expectation {
    /// The expectation of the run's mean squares: the discretised system (its time step) on
    /// the profile's lines.
    pub discretised: [f64; 7],
    /// The continuous system on the profile's lines: the profile's share of the bias alone.
    pub lines: [f64; 7],
}

/// The [`Expectation`] of the mean squares of `mc` run at time step `h` (s) and speed `speed`
/// (m/s) on the linear fixed-contact system whose frequency-domain model is `model` (the same
/// vehicle, track, damping and wheel positions), under `spectrum`. In parallel over chunks of
/// lines when `parallel`; bit-identical to serial.
///
/// # Errors
/// [`Error::InvalidParameter`] for `h` at or beyond the Nyquist limit of the band
/// (`2π f_hi h ≥ π`) or a bad profile; a numerical failure of the model at a line's frequency.
pub fn expected_mean_squares<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    mc: &MonteCarlo,
    h: f64,
    speed: f64,
    parallel: bool,
) -> Result<Expectation> {
    crate::error::positive("time_step", h)?;
    crate::error::positive("speed", speed)?;
    // 2π f_hi h < π, written so that a NaN band fails it too
    if (2.0 * mc.band_hz.1 * h).partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
        return Err(Error::InvalidParameter {
            name: "time_step",
            value: h,
            allowed: "below 1 / (2 f_max_hz): the band's top beneath the step's Nyquist frequency",
        });
    }
    let spec = mc.profile_spec(h, speed);
    spec.validate()?;
    let dom = spec.wavenumber_step();
    let lines: Vec<(f64, f64)> = spec.band().map(|(k, w)| (k as f64 * dom, w)).collect();
    let lags = model.lags(speed);
    let pem = |omega: f64, at: f64, resp: &Response, h: &[[A; 4]]| -> f64 {
        let row = &h[resp.row()];
        let y: Complex64 = row
            .iter()
            .zip(&lags)
            .map(|(z, t)| {
                Complex64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))
                    * Complex64::from_polar(1.0, -omega * t)
            })
            .sum();
        y.norm_sqr() * resp.psd_factor(at)
    };
    const CHUNK: usize = 128;
    let parts = crate::parallel::try_map(lines.len().div_ceil(CHUNK), parallel, |c| {
        let mut disc = [0.0; 7];
        let mut cont = [0.0; 7];
        for &(om, w) in &lines[c * CHUNK..((c + 1) * CHUNK).min(lines.len())] {
            let omega = om * speed;
            let warped = newmark_frequency(omega, h);
            // the one-sided line's mean square w S_r(Ω) ΔΩ; PSD factors hold the per-wheel 1/4
            let amp = w * spectrum.psd(om) * dom;
            let hc = model.transfer_array(omega)?.h;
            let hd = model.transfer_array(warped)?.h;
            for (k, resp) in SIMULATED_RESPONSES.iter().enumerate() {
                cont[k] += amp * pem(omega, omega, resp, &hc);
                disc[k] += amp * pem(omega, warped, resp, &hd);
            }
        }
        if disc.iter().chain(&cont).all(|x| x.is_finite()) {
            Ok((disc, cont))
        } else {
            Err(Error::NonFinite {
                what: "expected mean square",
                omega: lines[c * CHUNK].0 * speed,
            })
        }
    })?;
    let mut out = Expectation {
        discretised: [0.0; 7],
        lines: [0.0; 7],
    };
    for (d, c) in parts {
        for k in 0..7 {
            out.discretised[k] += d[k];
            out.lines[k] += c[k];
        }
    }
    Ok(out)
}

/// The mean squares a Monte Carlo run of any vehicle ([`super::MonteCarlo::run_outputs`]) estimates,
/// per series of [`super::SeriesResult::names`] (the vehicle's outputs, then its contact
/// forces).
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesExpectation {
    /// The expectation of the run's mean squares: the discretised system on the profile's
    /// lines.
    pub discretised: Vec<f64>,
    /// The continuous system on the profile's lines: the profile's share of the bias alone.
    pub lines: Vec<f64>,
}

/// [`expected_mean_squares`] for any vehicle: the [`SeriesExpectation`] of `mc` run at time
/// step `h` (s) and speed `speed` (m/s) on the linear fixed-contact system whose
/// frequency-domain model is `model` (the same vehicle, track, viscous damping and contact
/// positions: e.g. [`VehicleTrackModel::fem`] with the time domain's margin), under
/// `spectrum`, with the lags `t_j = d_j / V` of the vehicle's contacts. A series' value at a
/// line is `|Σ_j H_j(ω̃) e^{−iω t_j}|²` times the line's mean square, `H` the model's output or
/// contact-force row at the warped `ω̃` ([`newmark_frequency`]; a motion output's `(iω̃)^p`
/// included) for `discretised`, at `ω` for `lines`. In parallel over chunks of lines when
/// `parallel`; bit-identical to serial.
///
/// # Errors
/// As [`expected_mean_squares`].
pub fn expected_series_mean_squares<A: Field>(
    model: &VehicleTrackModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    mc: &MonteCarlo,
    h: f64,
    speed: f64,
    parallel: bool,
) -> Result<SeriesExpectation> {
    crate::error::positive("time_step", h)?;
    crate::error::positive("speed", speed)?;
    if (2.0 * mc.band_hz.1 * h).partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
        return Err(Error::InvalidParameter {
            name: "time_step",
            value: h,
            allowed: "below 1 / (2 f_max_hz): the band's top beneath the step's Nyquist frequency",
        });
    }
    let spec = mc.profile_spec(h, speed);
    spec.validate()?;
    let dom = spec.wavenumber_step();
    let lines: Vec<(f64, f64)> = spec.band().map(|(k, w)| (k as f64 * dom, w)).collect();
    let lags = model.vehicle().lags(speed)?;
    let q = model.vehicle().outputs().len() + lags.len();
    // |Σ_j H_rj e^{−iω t_j}|² of every output row, then every contact force's
    let rows = |omega: f64, at: f64| -> Result<Vec<f64>> {
        let t = model.transfer(at)?;
        let phase: Vec<Complex64> = lags
            .iter()
            .map(|t| Complex64::from_polar(1.0, -omega * t))
            .collect();
        let row = |m: &ndarray::Array2<A>, r: usize| -> f64 {
            let y: Complex64 = (0..lags.len())
                .map(|j| {
                    let z = m[[r, j]];
                    Complex64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im())) * phase[j]
                })
                .sum();
            y.norm_sqr()
        };
        Ok((0..t.outputs.nrows())
            .map(|r| row(&t.outputs, r))
            .chain((0..t.forces.nrows()).map(|r| row(&t.forces, r)))
            .collect())
    };
    const CHUNK: usize = 128;
    let parts = crate::parallel::try_map(lines.len().div_ceil(CHUNK), parallel, |c| {
        let (mut disc, mut cont) = (vec![0.0; q], vec![0.0; q]);
        for &(om, w) in &lines[c * CHUNK..((c + 1) * CHUNK).min(lines.len())] {
            let omega = om * speed;
            let amp = w * spectrum.psd(om) * dom;
            let hc = rows(omega, omega)?;
            let hd = rows(omega, newmark_frequency(omega, h))?;
            for k in 0..q {
                cont[k] += amp * hc[k];
                disc[k] += amp * hd[k];
            }
        }
        if disc.iter().chain(&cont).all(|x| x.is_finite()) {
            Ok((disc, cont))
        } else {
            Err(Error::NonFinite {
                what: "expected mean square",
                omega: lines[c * CHUNK].0 * speed,
            })
        }
    })?;
    let mut out = SeriesExpectation {
        discretised: vec![0.0; q],
        lines: vec![0.0; q],
    };
    for (d, c) in parts {
        for k in 0..q {
            out.discretised[k] += d[k];
            out.lines[k] += c[k];
        }
    }
    Ok(out)
}
