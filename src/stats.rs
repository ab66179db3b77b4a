//! PSD containers, frequency grids, integration and standard deviations.
//!
//! PSDs are **one-sided**. A [`Psd`] stores `S(ω)` per rad/s on an ascending grid of angular
//! frequencies; [`Psd::per_hz`] gives `S(f) = 2π S(ω)`. Variances are `σ² = ∫ S(ω) dω`
//! (trapezoidal rule on the grid), the same number as `∫ S(f) df`.

/// The analysis of the paper's Section 6: its band, its speed, and the density of the grid on
/// which σ converges. Every default of the study and paper layers comes from here.
pub mod defaults {
    /// Lower band limit, Hz (the irregularity PSDs are singular at 0).
    pub const F_MIN_HZ: f64 = 0.5;
    /// Upper band limit, Hz.
    pub const F_MAX_HZ: f64 = 1000.0;
    /// Vehicle speed, km/h.
    pub const SPEED_KMH: f64 = 100.0;
    /// Vehicle speed, m/s.
    pub const SPEED: f64 = SPEED_KMH / 3.6;
    /// Density factor of [`super::converged_grid`] and of the σ quadrature
    /// ([`crate::coupled::filon`]).
    pub const GRID_DENSITY: f64 = 0.5;
    /// Points of a scenario's output grid (`psd.csv`, pictures).
    pub const OUTPUT_POINTS: usize = 2000;
}

use std::f64::consts::PI;

/// Whether PSD values are per rad/s or per Hz.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PsdBasis {
    /// Per rad/s (how [`Psd`] stores them).
    PerRadPerSecond,
    /// Per Hz, `S(f) = 2π S(ω)`.
    PerHz,
}

/// A one-sided auto-PSD of one response on a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// What the response is (e.g. "car-body vertical acceleration").
    pub name: String,
    /// Unit of the response itself (e.g. "m/s^2"); the PSD is in `unit²` per rad/s or per Hz.
    pub unit: String,
    /// Angular frequencies, rad/s, ascending.
    pub omega: Vec<f64>,
    /// `S(ω)`, `unit²/(rad/s)`.
    pub values: Vec<f64>,
}

impl Psd {
    /// Frequencies in Hz.
    pub fn f_hz(&self) -> Vec<f64> {
        self.omega.iter().map(|w| w / (2.0 * PI)).collect()
    }

    /// Values in the given basis.
    pub fn values_in(&self, basis: PsdBasis) -> Vec<f64> {
        match basis {
            PsdBasis::PerRadPerSecond => self.values.clone(),
            PsdBasis::PerHz => self.values.iter().map(|v| 2.0 * PI * v).collect(),
        }
    }

    /// `S(f) = 2π S(ω)`, `unit²/Hz`.
    pub fn per_hz(&self) -> Vec<f64> {
        self.values_in(PsdBasis::PerHz)
    }

    /// The PSD's unit in a basis, e.g. `(m/s^2)^2/Hz`.
    pub fn psd_unit(&self, basis: PsdBasis) -> String {
        let per = match basis {
            PsdBasis::PerRadPerSecond => "(rad/s)",
            PsdBasis::PerHz => "Hz",
        };
        format!("({})^2/{per}", self.unit)
    }

    /// Variance over the whole grid, `∫ S(ω) dω`.
    pub fn variance(&self) -> f64 {
        trapezoid(&self.omega, &self.values)
    }

    /// Standard deviation over the whole grid.
    pub fn std(&self) -> f64 {
        self.variance().sqrt()
    }

    /// Standard deviation over the band `[f_lo, f_hi]` Hz (linear interpolation at the edges).
    pub fn std_band(&self, f_lo: f64, f_hi: f64) -> f64 {
        band_integral(&self.omega, &self.values, 2.0 * PI * f_lo, 2.0 * PI * f_hi).sqrt()
    }

    /// The frequency (Hz) of the largest value within `[f_lo, f_hi]` Hz.
    pub fn peak_hz(&self, f_lo: f64, f_hi: f64) -> Option<f64> {
        self.omega
            .iter()
            .zip(&self.values)
            .filter(|(w, _)| **w >= 2.0 * PI * f_lo && **w <= 2.0 * PI * f_hi)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(w, _)| w / (2.0 * PI))
    }
}

/// Trapezoidal rule `∫ y dx` on an ascending grid.
pub fn trapezoid(x: &[f64], y: &[f64]) -> f64 {
    x.windows(2)
        .zip(y.windows(2))
        .map(|(x, y)| 0.5 * (x[1] - x[0]) * (y[0] + y[1]))
        .sum()
}

/// `∫_a^b y dx` by the trapezoidal rule, interpolating `y` linearly at `a` and `b`.
pub fn band_integral(x: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let mut s = 0.0;
    for (xs, ys) in x.windows(2).zip(y.windows(2)) {
        let (x0, x1) = (xs[0].max(a), xs[1].min(b));
        if x1 <= x0 {
            continue;
        }
        let lerp = |t: f64| ys[0] + (ys[1] - ys[0]) * (t - xs[0]) / (xs[1] - xs[0]);
        s += 0.5 * (x1 - x0) * (lerp(x0) + lerp(x1));
    }
    s
}

/// `n` points geometrically spaced from `f0` to `f1` (both included; both > 0). Where `f1 / f0`
/// overflows (a subnormal `f0`), the points are spaced in the logarithms instead, so that every
/// point stays finite.
pub fn log_grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f0];
    }
    let ratio = f1 / f0;
    if !ratio.is_finite() {
        let (l0, l1) = (f0.ln(), f1.ln());
        let r = (l1 - l0) / (n - 1) as f64;
        return (0..n)
            .map(|i| match i {
                0 => f0,
                _ if i == n - 1 => f1,
                _ => (l0 + r * i as f64).exp(),
            })
            .collect();
    }
    let r = ratio.ln() / (n - 1) as f64;
    (0..n)
        .map(|i| {
            if i == n - 1 {
                f1
            } else {
                f0 * (r * i as f64).exp()
            }
        })
        .collect()
}

/// `n` points uniformly spaced from `f0` to `f1` (both included).
pub fn linear_grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f0];
    }
    (0..n)
        .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A grid in Hz on `[f_min, f_max]` dense enough that standard deviations are converged to
/// about 1e-4 relative (see the test `sigma_is_grid_independent`).
///
/// The spacing is `min(ρ f, Δ)` with ρ = 0.002 / `density` (the body's fine structure below
/// 2 Hz) and Δ = `ripple_hz` / (40 · `density`), where `ripple_hz` is the period of the
/// finest ripple in the response, `V / d_max` for wheels up to `d_max` apart (the lags of eq. 9).
/// Each frequency in `breaks_hz` (where the excitation PSD jumps) gets a point just below and
/// just above it.
pub fn converged_grid(
    f_min: f64,
    f_max: f64,
    ripple_hz: f64,
    breaks_hz: &[f64],
    density: f64,
) -> Vec<f64> {
    let rho = 0.002 / density;
    let dmax = (ripple_hz / (40.0 * density)).max(1e-6);
    let mut f = Vec::new();
    let mut x = f_min;
    while x < f_max {
        f.push(x);
        x += (rho * x).min(dmax).max(1e-9 * f_max);
    }
    f.push(f_max);
    for &b in breaks_hz {
        if b > f_min && b < f_max {
            f.push(b * (1.0 - 1e-9));
            f.push(b * (1.0 + 1e-9));
        }
    }
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// The frequencies (Hz) at which the temporal PSD of `spectrum` jumps at speed `speed` (m/s):
/// its wavenumber breakpoints Ω_b seen as f = Ω_b V / 2π. For [`converged_grid`].
pub fn breakpoints_hz(
    spectrum: &dyn crate::irregularity::IrregularitySpectrum,
    speed: f64,
) -> Vec<f64> {
    spectrum
        .breakpoints()
        .iter()
        .map(|&om| breakpoint_hz(om, speed))
        .collect()
}

/// The frequency (Hz) of the wavenumber breakpoint `om` (rad/m) at speed `speed` (m/s),
/// `f = Ω V / 2π`: one element of [`breakpoints_hz`] (non-decreasing in `om` at a positive
/// speed).
pub fn breakpoint_hz(om: f64, speed: f64) -> f64 {
    om * speed / (2.0 * PI)
}
