//! Track-irregularity samples: profiles `z(x)` drawn from any spectrum of
//! [`crate::irregularity`], by the spectral representation with random phases, and the Welch
//! estimate of a sampled profile's PSD (its check, and the check of time-domain results).
//!
//! # The spectral representation
//! On `N` points `x_n = n Δx` of a profile of length `L = N Δx` the wavenumbers are
//! `Ω_k = k ΔΩ`, `ΔΩ = 2π/L`, and
//! ```text
//!   z(x_n) = Σ_k √(2 w_k S_r(Ω_k) ΔΩ) cos(Ω_k x_n + φ_k)
//! ```
//! over the `k` (1 ≤ k < N/2) whose interval `[Ω_k − ΔΩ/2, Ω_k + ΔΩ/2]` meets the band of
//! wavelengths `[λ_min, λ_max]`, `w_k` the fraction of it inside (1 but at the band's edges),
//! the phases `φ_k` independent and uniform on [0, 2π). The sum is one inverse FFT (RustFFT).
//! Over its period `L` every sample has the mean square `Σ_k w_k S_r(Ω_k) ΔΩ` exactly — the
//! midpoint rule of `∫_band S_r dΩ`, second order in ΔΩ; across samples `z` is asymptotically
//! Gaussian.
//!
//! Phases come from ChaCha8 seeded with `seed`, one stream per sample index, drawn for every
//! `k` in order: a sample depends only on `(spectrum, spec, seed, index)`, so samples are
//! reproducible and bit-identical whether drawn one by one, serially or in parallel.

use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use num_complex::Complex64;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::f64::consts::PI;

/// The most points of one profile.
pub const MAX_POINTS: usize = 1 << 24;

/// What a profile is: its length, spacing and band of wavelengths (all in m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSpec {
    /// Length `L`, m (> 0); the profile is periodic with this period.
    pub length: f64,
    /// Spacing `Δx`, m (> 0, at most `λ_min / 2` so that the band is resolved).
    pub spacing: f64,
    /// Shortest wavelength, m (> 0).
    pub wavelength_min: f64,
    /// Longest wavelength, m (> `wavelength_min`, at most `length`).
    pub wavelength_max: f64,
}

/// A sampled profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Positions, m.
    pub x: Vec<f64>,
    /// Vertical irregularity, m.
    pub z: Vec<f64>,
}

impl ProfileSpec {
    /// Checks the spec.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field out of range, or `length` when the profile
    /// would have more than [`MAX_POINTS`] points.
    pub fn validate(&self) -> Result<()> {
        crate::error::positive("length", self.length)?;
        crate::error::positive("spacing", self.spacing)?;
        crate::error::positive("wavelength_min", self.wavelength_min)?;
        if !(self.wavelength_max.is_finite() && self.wavelength_max > self.wavelength_min) {
            return Err(Error::InvalidParameter {
                name: "wavelength_max",
                value: self.wavelength_max,
                allowed: "finite and > wavelength_min",
            });
        }
        if self.wavelength_max > self.length {
            return Err(Error::InvalidParameter {
                name: "wavelength_max",
                value: self.wavelength_max,
                allowed: "at most the profile's length",
            });
        }
        if self.spacing > 0.5 * self.wavelength_min {
            return Err(Error::InvalidParameter {
                name: "spacing",
                value: self.spacing,
                allowed: "at most wavelength_min / 2 (the shortest wave needs two points)",
            });
        }
        let n = self.length / self.spacing;
        if !(n.is_finite() && n.round() <= MAX_POINTS as f64) {
            return Err(Error::InvalidParameter {
                name: "length",
                value: self.length,
                allowed: "at most 2^24 points (length / spacing)",
            });
        }
        Ok(())
    }

    /// The number of points `N = round(L / Δx)` (at least 4).
    pub fn points(&self) -> usize {
        ((self.length / self.spacing).round() as usize).max(4)
    }

    /// `ΔΩ = 2π / (N Δx)`, rad/m.
    pub fn wavenumber_step(&self) -> f64 {
        2.0 * PI / (self.points() as f64 * self.spacing)
    }

    /// The lines `(k, w_k)` of the band: `Ω_k = k ΔΩ` stands for `[Ω_k − ΔΩ/2, Ω_k + ΔΩ/2]`, and
    /// `w_k` is the fraction of that interval inside the band (1 inside, less at its edges), so
    /// that `Σ_k w_k S(Ω_k) ΔΩ` is the midpoint rule of `∫_band S dΩ`, second order in ΔΩ.
    pub(crate) fn band(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let dom = self.wavenumber_step();
        let (lo, hi) = (
            2.0 * PI / self.wavelength_max,
            2.0 * PI / self.wavelength_min,
        );
        (1..self.points().div_ceil(2)).filter_map(move |k| {
            let om = k as f64 * dom;
            let w = ((om + 0.5 * dom).min(hi) - (om - 0.5 * dom).max(lo)) / dom;
            (w > 0.0).then_some((k, w.min(1.0)))
        })
    }
}

/// The mean square of every sample of `spec`: `Σ_k w_k S_r(Ω_k) ΔΩ` over the band's lines
/// (the midpoint rule of `∫_band S_r dΩ`, see the module documentation), m².
///
/// # Errors
/// As [`ProfileSpec::validate`].
pub fn mean_square(spectrum: &dyn IrregularitySpectrum, spec: &ProfileSpec) -> Result<f64> {
    spec.validate()?;
    let dom = spec.wavenumber_step();
    Ok(spec
        .band()
        .map(|(k, w)| spectrum.psd(k as f64 * dom) * w * dom)
        .sum())
}

/// Sample `index` of the profiles of `spectrum` and `spec` for `seed` (see the module
/// documentation).
///
/// # Errors
/// As [`ProfileSpec::validate`]; [`Error::NonFinite`] when the spectrum is not finite in the
/// band (`omega` names the wavenumber, rad/m).
pub fn sample(
    spectrum: &dyn IrregularitySpectrum,
    spec: &ProfileSpec,
    seed: u64,
    index: u64,
) -> Result<Profile> {
    let z = sample_shifted(spectrum, spec, seed, index, &[0.0])?.remove(0);
    Ok(Profile {
        x: (0..z.len()).map(|i| i as f64 * spec.spacing).collect(),
        z,
    })
}

/// Sample `index` of [`sample`] seen at the shifts `shifts` (m): for each shift `d` the profile
/// `z(x − d)` at the same points, by the same phases shifted by `−Ω_k d` (exact for any `d`,
/// the sample being periodic): what wheelsets `d_j` behind the first one meet.
///
/// # Errors
/// As [`sample`]; [`Error::InvalidInput`] naming `shifts` for a non-finite shift.
pub fn sample_shifted(
    spectrum: &dyn IrregularitySpectrum,
    spec: &ProfileSpec,
    seed: u64,
    index: u64,
    shifts: &[f64],
) -> Result<Vec<Vec<f64>>> {
    spec.validate()?;
    if shifts.iter().any(|d| !d.is_finite()) {
        return Err(Error::InvalidInput {
            name: "shifts",
            reason: format!("{shifts:?} must be finite"),
        });
    }
    let n = spec.points();
    let dom = spec.wavenumber_step();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    let phases: Vec<f64> = (0..n.div_ceil(2))
        .map(|_| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * 2.0 * PI)
        .collect();
    let mut amp = vec![0.0; n.div_ceil(2)];
    for (k, w) in spec.band() {
        let om = k as f64 * dom;
        let s = spectrum.psd(om);
        if !(s.is_finite() && s >= 0.0) {
            return Err(Error::NonFinite {
                what: "irregularity PSD",
                omega: om,
            });
        }
        amp[k] = (2.0 * s * w * dom).sqrt();
    }
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_inverse(n);
    Ok(shifts
        .iter()
        .map(|&d| {
            let mut c = vec![Complex64::new(0.0, 0.0); n];
            for (k, _) in spec.band() {
                c[k] = Complex64::from_polar(amp[k], phases[k] - k as f64 * dom * d);
            }
            fft.process(&mut c);
            c.iter().map(|v| v.re).collect()
        })
        .collect())
}

/// Samples `index` in `0..count` (in parallel when `parallel`; bit-identical to serial and to
/// [`sample`] one by one).
///
/// # Errors
/// As [`sample`].
pub fn samples(
    spectrum: &dyn IrregularitySpectrum,
    spec: &ProfileSpec,
    seed: u64,
    count: u64,
    parallel: bool,
) -> Result<Vec<Profile>> {
    let count = usize::try_from(count).map_err(|_| Error::InvalidParameter {
        name: "count",
        value: count as f64,
        allowed: "at most usize::MAX",
    })?;
    crate::parallel::try_map(count, parallel, |i| sample(spectrum, spec, seed, i as u64))
}

/// Welch's estimate of the one-sided PSD (per rad/m, or per rad/s for a time series with
/// `dx` in s) of `z` sampled every `dx`: Hann-windowed segments of `segment` points with 50 %
/// overlap, each periodogram `S(Ω_j) = 2 Δx |Σ_n w_n z_n e^{−iΩ_j x_n}|² / (2π Σ w_n²)`
/// (`Ω_j = 2π j / (segment Δx)`, 0 < j < segment/2), averaged. Returns `(Ω_j, S(Ω_j))`.
///
/// # Errors
/// [`Error::InvalidInput`] naming `segment` when it is below 8 or longer than `z`;
/// [`Error::InvalidParameter`] for a non-positive `dx`.
pub fn welch(z: &[f64], dx: f64, segment: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    crate::error::positive("dx", dx)?;
    if segment < 8 || segment > z.len() {
        return Err(Error::InvalidInput {
            name: "segment",
            reason: format!(
                "{segment} points for a record of {}: must be in 8..=record length",
                z.len()
            ),
        });
    }
    let w: Vec<f64> = (0..segment)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
        .collect();
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(segment);
    let step = segment / 2;
    let bins = segment.div_ceil(2);
    let mut acc = vec![0.0; bins];
    let mut count = 0usize;
    let mut start = 0;
    let mut buf = vec![Complex64::new(0.0, 0.0); segment];
    while start + segment <= z.len() {
        for (b, (zi, wi)) in buf.iter_mut().zip(z[start..start + segment].iter().zip(&w)) {
            *b = Complex64::new(zi * wi, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
        count += 1;
        start += step;
    }
    let scale = 2.0 * dx / (2.0 * PI * w2 * count as f64);
    let dom = 2.0 * PI / (segment as f64 * dx);
    Ok((1..bins).map(|j| (j as f64 * dom, acc[j] * scale)).unzip())
}
