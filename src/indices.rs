//! Outputs railway engineers expect, from one-sided PSDs: band σ, 1/3-octave band spectra, the
//! ISO 2631-1 Wk-weighted RMS and the Sperling ride index of the car-body vertical acceleration,
//! and wheel–rail force statistics.
//!
//! All responses of a linear system under a zero-mean stationary Gaussian excitation are
//! zero-mean Gaussian, so their RMS equals their σ.
//!
//! # References
//! - ISO 2631-1:1997, *Mechanical vibration and shock — Evaluation of human exposure to
//!   whole-body vibration*, Annex A (weighting Wk, vertical, seated/standing).
//! - IEC 61260-1:2014, *Octave-band and fractional-octave-band filters* (base-10 band centres).
//! - E. Sperling, H. Betzhold, *Beitrag zur Beurteilung des Fahrkomforts in Schienenfahrzeugen*,
//!   Glasers Annalen 80 (1956); vertical frequency weighting as in GB/T 5599.

use crate::stats::{band_integral, Psd};
use std::f64::consts::PI;

/// The ISO 2631-1 (Annex A) frequency weighting Wk (vertical), magnitude at `f_hz`:
/// band limiting (0.4 Hz high-pass, 100 Hz low-pass, Q = 1/√2), acceleration–velocity transition
/// (f3 = f4 = 12.5 Hz, Q4 = 0.63) and upward step (f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz,
/// Q6 = 0.91).
pub fn iso2631_wk(f_hz: f64) -> f64 {
    let p = num_complex::Complex64::new(0.0, 2.0 * PI * f_hz);
    let w = |f: f64| 2.0 * PI * f;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    let one = num_complex::Complex64::new(1.0, 0.0);
    let s2 = std::f64::consts::SQRT_2;
    let hh = (one / (one + s2 * w1 / p + (w1 / p).powi(2))).norm();
    let hl = (one / (one + s2 * p / w2 + (p / w2).powi(2))).norm();
    let ht = ((one + p / w3) / (one + p / (q4 * w4) + (p / w4).powi(2))).norm();
    let hs = ((one + p / (q5 * w5) + (p / w5).powi(2)) / (one + p / (q6 * w6) + (p / w6).powi(2)))
        .norm()
        * (w5 / w6).powi(2);
    hh * hl * ht * hs
}

/// The ISO 2631-1 frequency-weighted RMS acceleration `a_w = (∫ Wk(f)² S_a(f) df)^{1/2}`, m/s²,
/// of an acceleration PSD (in m/s²) over its whole grid.
pub fn iso2631_weighted_rms(acc: &Psd) -> f64 {
    let w: Vec<f64> = acc
        .omega
        .iter()
        .zip(&acc.values)
        .map(|(om, s)| iso2631_wk(om / (2.0 * PI)).powi(2) * s)
        .collect();
    crate::stats::trapezoid(&acc.omega, &w).sqrt()
}

/// Sperling's vertical frequency weighting `F(f)`: `0.325 f²` (0.5–5.9 Hz), `400/f²`
/// (5.9–20 Hz), `1` above 20 Hz (`f` in Hz).
pub fn sperling_weight(f_hz: f64) -> f64 {
    if f_hz < 5.9 {
        0.325 * f_hz * f_hz
    } else if f_hz < 20.0 {
        400.0 / (f_hz * f_hz)
    } else {
        1.0
    }
}

/// The Sperling ride index `W_z` of a car-body vertical acceleration PSD (m/s²), evaluated on the
/// 1/3-octave bands of [`third_octave_bands`] from 0.5 to 30 Hz:
/// ```text
///   W_z = 0.896 (Σ_i a_i³ F(f_i) / f_i)^{1/10},   a_i = √2 σ_i in cm/s²
/// ```
/// with `σ_i` the band RMS and `f_i` the band centre (Hz); `a_i` is the amplitude of the sinusoid
/// with that RMS. Sperling's formula is for discrete components, so the index depends on the band
/// choice; 1/3-octave bands are the common practice for random vibration. Comfort scale: 1 just
/// noticeable, 2 clearly noticeable, 2.5 more pronounced but not unpleasant, 3 strong, 4 very
/// unpleasant.
pub fn sperling_index(acc: &Psd) -> f64 {
    sperling_from_bands(&third_octave_bands(acc, 0.5, 30.0))
}

/// Sperling's `W_z` from 1/3-octave band RMS values (m/s²), as [`sperling_index`] sums them;
/// the bands are used as given (pass those with centres in 0.5–30 Hz).
pub fn sperling_from_bands(bands: &[Band]) -> f64 {
    let sum: f64 = bands
        .iter()
        .map(|b| {
            let a_cm = std::f64::consts::SQRT_2 * b.rms * 100.0;
            a_cm.powi(3) * sperling_weight(b.centre_hz) / b.centre_hz
        })
        .sum();
    0.896 * sum.powf(0.1)
}

/// One fractional-octave band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Nominal (exact base-10) centre frequency, Hz.
    pub centre_hz: f64,
    /// Lower edge, Hz.
    pub lower_hz: f64,
    /// Upper edge, Hz.
    pub upper_hz: f64,
    /// RMS (= σ) of the response within the band, in the response's unit.
    pub rms: f64,
}

/// 1/3-octave band spectrum (IEC 61260-1, base 10: centres `10^{k/10}` Hz, edges at
/// `centre · 10^{±1/20}`) of the bands whose centres lie in `[f_lo, f_hi]` Hz; each band's RMS
/// is `(∫_band S(f) df)^{1/2}`, using only the part of the band covered by the PSD's grid.
pub fn third_octave_bands(psd: &Psd, f_lo: f64, f_hi: f64) -> Vec<Band> {
    third_octave_bands_with(f_lo, f_hi, |lo, hi| {
        band_integral(&psd.omega, &psd.values, 2.0 * PI * lo, 2.0 * PI * hi)
    })
}

/// The 1/3-octave bands of [`third_octave_bands`] whose centres lie in `[f_lo, f_hi]` Hz, with
/// each band's variance `variance(lower_hz, upper_hz)` computed by the caller (e.g. by
/// [`crate::coupled::filon`]).
pub fn third_octave_bands_with(
    f_lo: f64,
    f_hi: f64,
    mut variance: impl FnMut(f64, f64) -> f64,
) -> Vec<Band> {
    third_octave_edges(f_lo, f_hi)
        .into_iter()
        .map(|(c, lo, hi)| Band {
            centre_hz: c,
            lower_hz: lo,
            upper_hz: hi,
            rms: variance(lo, hi).max(0.0).sqrt(),
        })
        .collect()
}

/// `(centre, lower, upper)` (Hz) of the 1/3-octave bands whose centres lie in `[f_lo, f_hi]`.
pub fn third_octave_edges(f_lo: f64, f_hi: f64) -> Vec<(f64, f64, f64)> {
    let k0 = (10.0 * f_lo.log10()).ceil() as i64;
    let k1 = (10.0 * f_hi.log10()).floor() as i64;
    (k0..=k1)
        .map(|k| {
            let c = 10f64.powf(k as f64 / 10.0);
            (c, c * 10f64.powf(-0.05), c * 10f64.powf(0.05))
        })
        .collect()
}

/// Statistics of a wheel–rail force about its static value `P_0` (Gaussian dynamic part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceStats {
    /// σ of the dynamic force, N.
    pub std_n: f64,
    /// Static wheel load `P_0`, N.
    pub static_load_n: f64,
    /// Dynamic load coefficient σ/P_0.
    pub dynamic_load_coefficient: f64,
    /// 3σ maximum of the total force, `P_0 + 3σ`, N.
    pub max_3sigma_n: f64,
    /// RMS of the total force, `(P_0² + σ²)^{1/2}`, N.
    pub total_rms_n: f64,
    /// Probability that the wheel unloads, `P(f_dyn < −P_0) = Φ(−P_0/σ)`.
    pub unloading_probability: f64,
}

/// Force statistics from the dynamic σ and the static load (both per wheel, N).
pub fn force_stats(std_n: f64, static_load_n: f64) -> ForceStats {
    ForceStats {
        std_n,
        static_load_n,
        dynamic_load_coefficient: std_n / static_load_n,
        max_3sigma_n: static_load_n + 3.0 * std_n,
        total_rms_n: (static_load_n * static_load_n + std_n * std_n).sqrt(),
        unloading_probability: normal_cdf(-static_load_n / std_n),
    }
}

/// Standard normal CDF Φ(x) = erfc(−x/√2)/2, by `libm::erfc` (a port of FreeBSD's msun,
/// accurate to about an ulp; it replaced a rational approximation of relative error 1.2e-7,
/// which the unloading probability far in the tail, Φ(−P₀/σ), inherited).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}
