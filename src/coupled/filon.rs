//! Variances whose cost does not grow as the vehicle slows down: PEM in lag-separated form,
//! integrated by Filon-type quadrature.
//!
//! # Why
//! The PEM PSD of a response `r` (eqs 9, 29) is
//! ```text
//!   S_r(ω) = S̃(ω) |Σ_j H_rj(ω) e^{−iω t_j}|²
//!          = S̃ Σ_j |H_rj|²  +  2 Re Σ_{j<k} S̃ H_rj H̄_rk e^{−iω (t_j − t_k)}.
//! ```
//! The transfers `H_rj` of the standing vehicle do not depend on the speed `V`; the lags
//! `t_j = d_j / V` do, and they put ripples of period `V / (d_k − d_j)` on `S_r`. A trapezoidal
//! rule on `S_r` needs a grid finer than those ripples, so its size grows as `1/V`
//! ([`crate::stats::converged_grid`], kept as the oracle of this module's tests).
//!
//! Here each smooth factor `g(ω)` — `S̃ Σ_j |H_rj|²` and the six `S̃ H_rj H̄_rk` — is
//! interpolated by a quadratic on each panel `[ω_a, ω_a + 2h]` (three nodes, the panel's ends
//! and midpoint), and the product with `e^{−iωτ}` is integrated exactly (Filon's method):
//! ```text
//!   ∫_{m−h}^{m+h} g(ω) e^{−iωτ} dω ≈ h e^{−iτm} [ g_m μ₀(θ) + ½(g₊ − g₋) μ₁(θ) + ½(g₊ − 2g_m + g₋) μ₂(θ) ],
//!   μ_n(θ) = ∫_{−1}^{1} s^n e^{−iθs} ds,   θ = τh.
//! ```
//! For `τ = 0` this is Simpson's rule. The panels are geometric (relative width `2ρ`, with
//! `ρ = 0.002 / density`, the resolution the smooth factors need: the car body's modes near
//! 1 Hz), break at every requested band edge and at every frequency where the spectrum jumps,
//! and do not depend on the speed: the work is `ln(f_max/f_min) / ρ` transfers whatever `V`.
//!
//! A [`Weight`] (e.g. ISO 2631-1 Wk²) multiplies the smooth factors at the nodes; it is smooth
//! within every band.

use super::{CoupledModel, Fallback, Response, WHEELS};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::scalar::{to_f64, Field};
use num_complex::Complex64;
use std::f64::consts::PI;

/// The pairs `(j, k)`, `j < k`, of the four wheelsets.
const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// Panels per parallel chunk: fixed, so that the summation order (and the result, to the bit)
/// does not depend on the number of threads.
const CHUNK: usize = 64;

/// One variance to compute: `∫_{f_lo}^{f_hi} w(f) S_r(f) df` of `response`, with `S` the
/// one-sided PEM PSD (the same number as `∫ w S(ω) dω` per rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandVariance {
    /// The response.
    pub response: Response,
    /// Lower band edge, Hz (> 0).
    pub f_lo_hz: f64,
    /// Upper band edge, Hz (> `f_lo_hz`).
    pub f_hi_hz: f64,
    /// A weight on the PSD.
    pub weight: Weight,
}

/// A frequency weighting of a PSD, smooth within the bands it is used on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weight {
    /// No weighting.
    None,
    /// ISO 2631-1 Wk² (vertical comfort, [`crate::indices::iso2631_wk`]).
    Iso2631Wk,
}

impl Weight {
    /// The factor on the PSD at `f_hz`.
    pub fn at(self, f_hz: f64) -> f64 {
        match self {
            Weight::None => 1.0,
            Weight::Iso2631Wk => crate::indices::iso2631_wk(f_hz).powi(2),
        }
    }
}

impl BandVariance {
    /// The unweighted variance of `response` over `[f_lo_hz, f_hi_hz]`.
    pub fn new(response: Response, f_lo_hz: f64, f_hi_hz: f64) -> Self {
        Self {
            response,
            f_lo_hz,
            f_hi_hz,
            weight: Weight::None,
        }
    }

    /// The same band with a weight.
    pub fn weighted(mut self, weight: Weight) -> Self {
        self.weight = weight;
        self
    }
}

/// The variances of a [`variances`] call and what computing them took.
#[derive(Debug, Clone, PartialEq)]
pub struct Variances {
    /// One value per request, in the order asked (response unit², weighted).
    pub values: Vec<f64>,
    /// The number of frequencies at which the coupled system was solved.
    pub solves: usize,
    /// Frequencies the planned kernel declined (solved by LAPACK), ascending.
    pub fallbacks: Vec<Fallback>,
}

/// The panels (Hz, ascending, contiguous) of the Filon quadrature over `[min lo, max hi]` of
/// `bands`: geometric panels of relative width at most `2ρ`, `ρ = 0.002 / density`, breaking
/// at every band edge and every frequency in `breaks_hz` inside the span.
///
/// # Errors
/// [`Error::InvalidParameter`] for a band that is not `0 < lo < hi`, finite, or a density
/// outside `[0.01, 100]`.
pub fn panels(bands: &[(f64, f64)], breaks_hz: &[f64], density: f64) -> Result<Vec<(f64, f64)>> {
    if !(density.is_finite() && (0.01..=100.0).contains(&density)) {
        return Err(Error::InvalidParameter {
            name: "density",
            value: density,
            allowed: "in [0.01, 100]",
        });
    }
    let mut edges = Vec::with_capacity(2 * bands.len() + breaks_hz.len());
    for &(lo, hi) in bands {
        if !(lo.is_finite() && lo > 0.0) {
            return Err(Error::InvalidParameter {
                name: "f_lo_hz",
                value: lo,
                allowed: "finite and > 0",
            });
        }
        if !(hi.is_finite() && hi > lo) {
            return Err(Error::InvalidParameter {
                name: "f_hi_hz",
                value: hi,
                allowed: "finite and > f_lo_hz",
            });
        }
        edges.push(lo);
        edges.push(hi);
    }
    if edges.is_empty() {
        return Ok(Vec::new());
    }
    let (first, last) = edges
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    edges.extend(breaks_hz.iter().filter(|&&b| b > first && b < last));
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let width = 2.0 * 0.002 / density;
    let mut out = Vec::new();
    for w in edges.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b / a).ln() / width).ceil().max(1.0) as usize;
        let r = (b / a).ln() / n as f64;
        let mut lo = a;
        for i in 1..=n {
            let hi = if i == n { b } else { a * (r * i as f64).exp() };
            out.push((lo, hi));
            lo = hi;
        }
    }
    Ok(out)
}

/// `μ_n(θ) = ∫_{−1}^{1} s^n e^{−iθs} ds` for n = 0, 1, 2 (series for |θ| < 1, closed forms
/// above).
fn moments(theta: f64) -> [Complex64; 3] {
    let t = theta;
    if t.abs() < 1.0 {
        // μ0 = 2 Σ (−1)^k θ^{2k}/((2k)!(2k+1)), μ2 = 2 Σ (−1)^k θ^{2k}/((2k)!(2k+3)),
        // μ1 = −2i Σ (−1)^k θ^{2k+1}/((2k+1)!(2k+3)); ten terms leave < 1e-19 for |θ| < 1.
        let t2 = t * t;
        let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
        let mut even = 1.0; // θ^{2k}/(2k)!, signed
        let mut odd = t; // θ^{2k+1}/(2k+1)!, signed
        for k in 0..10 {
            let kk = 2.0 * k as f64;
            m0 += even / (kk + 1.0);
            m2 += even / (kk + 3.0);
            m1 += odd / (kk + 3.0);
            even *= -t2 / ((kk + 1.0) * (kk + 2.0));
            odd *= -t2 / ((kk + 2.0) * (kk + 3.0));
        }
        [
            Complex64::new(2.0 * m0, 0.0),
            Complex64::new(0.0, -2.0 * m1),
            Complex64::new(2.0 * m2, 0.0),
        ]
    } else {
        let (s, c) = t.sin_cos();
        [
            Complex64::new(2.0 * s / t, 0.0),
            Complex64::new(0.0, -2.0 * (s - t * c) / (t * t)),
            Complex64::new(2.0 * ((t * t - 2.0) * s + 2.0 * t * c) / (t * t * t), 0.0),
        ]
    }
}

/// `∫_{m−h}^{m+h} g(ω) e^{−iωτ} dω` for the quadratic `g` through `g = [g(m−h), g(m), g(m+h)]`,
/// given `rot = e^{−iτm}` and the moments `μ_n(τh)`.
#[inline]
fn panel(g: [Complex64; 3], rot: Complex64, mom: [Complex64; 3], h: f64) -> Complex64 {
    rot * (g[1] * mom[0] + 0.5 * (g[2] - g[0]) * mom[1] + 0.5 * (g[2] - 2.0 * g[1] + g[0]) * mom[2])
        * h
}

/// The smooth factors of one response at one node: `S̃ Σ_j |H_j|²` and `S̃ H_j H̄_k` per pair,
/// times the response's PSD factor and the weight.
#[derive(Clone, Copy)]
struct Factors {
    diag: f64,
    cross: [Complex64; 6],
}

fn factors(h: &[Complex64; WHEELS], scale: f64) -> Factors {
    Factors {
        diag: scale * h.iter().map(|z| z.norm_sqr()).sum::<f64>(),
        cross: PAIRS.map(|(j, k)| h[j] * h[k].conj() * scale),
    }
}

/// Variances of the PEM PSDs of `model` at `speed` (m/s) under `spectrum`, by the Filon
/// quadrature of the module documentation, one per request of `bands`; `density` scales the
/// panel count (0.5 converges σ to about 1e-7 relative at the paper's case; see the tests).
/// In parallel over fixed chunks of panels when `parallel`; bit-identical to serial.
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad speed, response, band or density; a numerical failure
/// at the first frequency (in ascending order) that fails.
pub fn variances<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    bands: &[BandVariance],
    density: f64,
    parallel: bool,
) -> Result<Variances> {
    crate::error::positive("speed", speed)?;
    for b in bands {
        b.response.validate()?;
    }
    let spans: Vec<(f64, f64)> = bands.iter().map(|b| (b.f_lo_hz, b.f_hi_hz)).collect();
    let breaks = crate::stats::breakpoints_hz(spectrum, speed);
    let panels = panels(&spans, &breaks, density)?;
    // each request covers a contiguous range of panels (its edges are panel ends)
    let ranges: Vec<(usize, usize)> = bands
        .iter()
        .map(|b| {
            let i0 = panels.partition_point(|p| p.0 < b.f_lo_hz);
            let i1 = panels.partition_point(|p| p.1 <= b.f_hi_hz);
            (i0, i1)
        })
        .collect();
    // the distinct (response, weight) integrands
    let mut integrands: Vec<(Response, Weight)> = Vec::new();
    let which: Vec<usize> = bands
        .iter()
        .map(|b| {
            let key = (b.response, b.weight);
            match integrands.iter().position(|q| *q == key) {
                Some(i) => i,
                None => {
                    integrands.push(key);
                    integrands.len() - 1
                }
            }
        })
        .collect();
    let lags = model.lags(speed);
    let taus: [f64; 6] = PAIRS.map(|(j, k)| lags[j] - lags[k]);
    let transfer =
        |f_hz: f64| -> Result<([[Complex64; WHEELS]; super::OUTPUTS], Option<Fallback>)> {
            let omega = 2.0 * PI * f_hz;
            let (h, rail) = model.transfer_array_unchecked(omega)?;
            let h =
                h.map(|row| row.map(|z| Complex64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))));
            if h.iter()
                .flatten()
                .all(|z| z.re.is_finite() && z.im.is_finite())
            {
                Ok((h, rail.fallback.map(|reason| Fallback { omega, reason })))
            } else {
                Err(Error::NonFinite {
                    what: "transfer matrix",
                    omega,
                })
            }
        };
    let chunk_sums = |c: usize| -> Result<(Vec<f64>, Vec<Fallback>, usize)> {
        let ps = &panels[c * CHUNK..((c + 1) * CHUNK).min(panels.len())];
        let mut sums = vec![0.0; bands.len()];
        // one panel's integral per integrand, reused from panel to panel
        let mut contrib = vec![0.0; integrands.len()];
        let mut fallbacks = Vec::new();
        let mut left = transfer(ps[0].0)?;
        let mut solves = 1;
        fallbacks.extend(left.1.take());
        for (p, &(a, b)) in ps.iter().enumerate() {
            let index = c * CHUNK + p;
            let mut mid = transfer(0.5 * (a + b))?;
            let mut right = transfer(b)?;
            solves += 2;
            fallbacks.extend(mid.1.take());
            fallbacks.extend(right.1.take());
            let wa = 2.0 * PI * a;
            let wb = 2.0 * PI * b;
            let wm = 0.5 * (wa + wb);
            let h = 0.5 * (wb - wa);
            // the spectrum just inside the panel, so that a jump at an end is on the right side
            let nudge = 1e-12;
            let s = [
                spectrum.temporal_psd(wa * (1.0 + nudge), speed),
                spectrum.temporal_psd(wm, speed),
                spectrum.temporal_psd(wb * (1.0 - nudge), speed),
            ];
            let rot: [Complex64; 6] = taus.map(|tau| Complex64::from_polar(1.0, -tau * wm));
            let mom: [[Complex64; 3]; 6] = taus.map(|tau| moments(tau * h));
            let filon = |g: [Complex64; 3], k: usize| panel(g, rot[k], mom[k], h);
            let nodes = [
                (&left.0, wa, s[0]),
                (&mid.0, wm, s[1]),
                (&right.0, wb, s[2]),
            ];
            for (c, (resp, weight)) in contrib.iter_mut().zip(&integrands) {
                let f: [Factors; 3] = nodes.map(|(hm, w, st)| {
                    let wt = weight.at(w / (2.0 * PI));
                    factors(&hm[resp.row()], st * resp.psd_factor(w) * wt)
                });
                let diag = h / 3.0 * (f[0].diag + 4.0 * f[1].diag + f[2].diag);
                let cross: f64 = (0..6)
                    .map(|k| filon([f[0].cross[k], f[1].cross[k], f[2].cross[k]], k).re)
                    .sum();
                *c = diag + 2.0 * cross;
            }
            for (q, &(i0, i1)) in ranges.iter().enumerate() {
                if (i0..i1).contains(&index) {
                    sums[q] += contrib[which[q]];
                }
            }
            left = right;
        }
        Ok((sums, fallbacks, solves))
    };
    let chunks = panels.len().div_ceil(CHUNK);
    let parts = crate::parallel::try_map(chunks, parallel, chunk_sums)?;
    let mut values = vec![0.0; bands.len()];
    let mut fallbacks: Vec<Fallback> = Vec::new();
    let mut solves = 0;
    for (s, fb, n) in parts {
        for (v, x) in values.iter_mut().zip(s) {
            *v += x;
        }
        for f in fb {
            if fallbacks
                .last()
                .is_none_or(|l| l.omega.to_bits() != f.omega.to_bits())
            {
                fallbacks.push(f);
            }
        }
        solves += n;
    }
    Ok(Variances {
        values,
        solves,
        fallbacks,
    })
}

#[cfg(test)]
mod tests {
    use super::{moments, panel};
    use num_complex::Complex64;

    /// The panel rule is exact for a quadratic `g`, at any τ: against the closed-form
    /// antiderivative of `(c0 + c1 ω + c2 ω²) e^{aω}`, `a = −iτ` (Simpson's rule where that
    /// cancels).
    #[test]
    fn panel_is_exact_for_quadratics() {
        let (c0, c1, c2) = (
            Complex64::new(1.5, -0.3),
            Complex64::new(-0.2, 0.7),
            Complex64::new(0.05, 0.01),
        );
        let g = |w: f64| c0 + c1 * w + c2 * w * w;
        for (m, h) in [(3.0, 0.5), (100.0, 2.0), (7.0, 1e-3)] {
            for tau in [0.0, 1e-3, 0.7, 3.0, 250.0, -40.0] {
                let got = panel(
                    [g(m - h), g(m), g(m + h)],
                    Complex64::from_polar(1.0, -tau * m),
                    moments(tau * h),
                    h,
                );
                let want = if tau == 0.0 {
                    let f = |w: f64| c0 * w + c1 * w * w / 2.0 + c2 * w * w * w / 3.0;
                    f(m + h) - f(m - h)
                } else if tau.abs() < 0.5 {
                    // the antiderivative cancels badly here: composite Simpson of an integrand
                    // that is nearly quadratic
                    simpson(
                        |w| g(w) * Complex64::from_polar(1.0, -tau * w),
                        m - h,
                        m + h,
                        2000,
                    )
                } else {
                    let a = Complex64::new(0.0, -tau);
                    let f = |w: f64| {
                        (a * w).exp()
                            * (c0 / a
                                + c1 * (w / a - 1.0 / (a * a))
                                + c2 * (w * w / a - 2.0 * w / (a * a) + 2.0 / (a * a * a)))
                    };
                    f(m + h) - f(m - h)
                };
                let scale = want.norm().max(1e-3 * g(m).norm() * h);
                assert!(
                    (got - want).norm() < 1e-10 * scale,
                    "m {m} h {h} τ {tau}: {got} vs {want}"
                );
            }
        }
    }

    /// Composite Simpson's rule of `f` on `[a, b]` with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> Complex64, a: f64, b: f64, n: usize) -> Complex64 {
        let d = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                f(a + i as f64 * d) * w
            })
            .sum::<Complex64>()
            * (d / 3.0)
    }

    #[test]
    fn moments_match_quadrature_on_both_sides_of_the_switch() {
        for theta in [
            0.0, 1e-6, 0.3, 0.999_999, 1.0, 1.000_001, 2.5, 17.0, -0.7, -4.0,
        ] {
            for (n, m) in moments(theta).into_iter().enumerate() {
                let q = simpson(
                    |s| s.powi(n as i32) * Complex64::from_polar(1.0, -theta * s),
                    -1.0,
                    1.0,
                    20000,
                );
                assert!((m - q).norm() < 1e-11, "θ = {theta}, n = {n}: {m} vs {q}");
            }
        }
    }
}
