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

/// The default relative tolerance on every σ of [`variances`] and of a scenario's
/// `[analysis] sigma_tolerance`.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// The default most solves of one [`variances`] call (initial panels and refinement): about
/// 2 s of the paper's case on one core.
pub const DEFAULT_MAX_SOLVES: usize = 1_000_000;

/// The narrowest panel refinement makes, relative to its frequency: below this the nodes'
/// frequencies lose their digits.
const MIN_RELATIVE_WIDTH: f64 = 1e-11;

/// Rounds of refinement at most: a round refines every initial panel whose error exceeds its
/// share of the tolerance; a further round is needed only when a round's refined values change
/// the variances (and so the tolerances) enough to leave some request outside.
const MAX_ROUNDS: usize = 4;

/// Settings of the adaptive quadrature of [`variances_to`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// Scales the number of initial panels, in `[0.01, 100]` (default
    /// [`crate::stats::defaults::GRID_DENSITY`] = 0.5): initial panels of relative width at
    /// most `4ρ`, `ρ = 0.002 / density`, each evaluated at five nodes ([`panels`]).
    pub density: f64,
    /// Relative tolerance on every σ, in `[1e-10, 1e-2]` (default [`DEFAULT_TOLERANCE`]):
    /// refinement goes on until the estimated error of every variance is at most
    /// `2 · tolerance` times the variance (σ's relative error is half its variance's).
    pub tolerance: f64,
    /// The most solves of the coupled system the quadrature may take, initial panels and
    /// refinement together (default [`DEFAULT_MAX_SOLVES`]). Refinement stops there and the
    /// result says so ([`Variances::converged`]); the initial panels are always evaluated.
    pub max_solves: usize,
}

impl Default for Accuracy {
    fn default() -> Self {
        Self {
            density: crate::stats::defaults::GRID_DENSITY,
            tolerance: DEFAULT_TOLERANCE,
            max_solves: DEFAULT_MAX_SOLVES,
        }
    }
}

impl Accuracy {
    /// The default accuracy with the initial panel density `density`.
    pub fn with_density(density: f64) -> Self {
        Self {
            density,
            ..Self::default()
        }
    }

    /// Checks the ranges documented on the fields.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.density.is_finite() && (0.01..=100.0).contains(&self.density)) {
            return Err(Error::InvalidParameter {
                name: "density",
                value: self.density,
                allowed: "in [0.01, 100]",
            });
        }
        if !(self.tolerance.is_finite() && (1e-10..=1e-2).contains(&self.tolerance)) {
            return Err(Error::InvalidParameter {
                name: "sigma_tolerance",
                value: self.tolerance,
                allowed: "in [1e-10, 1e-2]",
            });
        }
        Ok(())
    }
}

/// The variances of a [`variances`] call, their estimated errors, and what computing them took.
#[derive(Debug, Clone, PartialEq)]
pub struct Variances {
    /// One value per request, in the order asked (response unit², weighted).
    pub values: Vec<f64>,
    /// Per value, the estimated absolute error (response unit², weighted): the sum over the final
    /// panels of `|whole-panel rule − the two half-panel rules|`, the value being the halves'.
    /// Where the integrand is resolved this overstates the error of the halves (about 8–16× for
    /// smooth factors); it does not see a feature that falls between every node of a panel,
    /// which is why panels also break at the lightly damped poles ([`pole_breaks_hz`]).
    pub errors: Vec<f64>,
    /// The relative tolerance on σ that was asked for.
    pub tolerance: f64,
    /// Whether every estimated error is within the tolerance (`errors[q] ≤ 2 · tolerance ·
    /// values[q]`); false when refinement ran out of solves ([`Accuracy::max_solves`]) or
    /// reached the narrowest panel first. When false, `errors` are estimates from panels that
    /// have not resolved every peak, not bounds: on the undamped track (ν = 0, 0.5–350 Hz,
    /// stopped at 2e4 of the 4e4 solves it needs) the actual errors were up to 10 times the
    /// estimates.
    pub converged: bool,
    /// The number of frequencies at which the coupled system was solved.
    pub solves: usize,
    /// Frequencies the planned kernel declined (solved by LAPACK), ascending.
    pub fallbacks: Vec<Fallback>,
}

impl Variances {
    /// The estimated relative error of each σ, `errors / (2 · values)` (0 where both are 0,
    /// infinite where only the value is).
    pub fn sigma_relative_errors(&self) -> Vec<f64> {
        self.values
            .iter()
            .zip(&self.errors)
            .map(|(&v, &e)| if e == 0.0 { 0.0 } else { e / (2.0 * v.abs()) })
            .collect()
    }
}

/// The initial panels (Hz, ascending, contiguous) of the quadrature over `[min lo, max hi]` of
/// `bands`: geometric panels of relative width at most `4ρ`, `ρ = 0.002 / density`, breaking
/// at every band edge and every frequency in `breaks_hz` inside the span. Each is evaluated at
/// five equally spaced nodes: the rule over the whole panel and over its two halves.
///
/// # Errors
/// [`Error::InvalidParameter`] for a band that is not `0 < lo < hi`, finite, or a density
/// outside `[0.01, 100]`.
pub fn panels(bands: &[(f64, f64)], breaks_hz: &[f64], density: f64) -> Result<Vec<(f64, f64)>> {
    Accuracy::with_density(density).validate()?;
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
    let width = 4.0 * 0.002 / density;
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

/// The frequencies (Hz) at which the quadrature's panels break around the lightly damped poles
/// of `vehicle` on its contact springs over rigid rails — the poles of the rigid track's
/// integrand itself, and the stiff-track limit of the others.
///
/// A pole `λ` of `M ẍ + C ẋ + (K + k_h Σ_w e_w e_wᵀ) x = 0` with damping ratio
/// `ζ = −Re λ / |λ| < 0.05` and natural frequency `f_n = |λ| / 2π` gives breaks at
/// `f_n (1 + k ζ)`, `k = −2 … 2`: its peak (half-power width `2ζ f_n`, narrower than an
/// initial panel at ζ below about 0.4 %) is then always on a node, and its flanks on panels
/// a few half-widths wide, which refinement takes from there. Without the breaks, a peak
/// narrower than the node spacing can fall between every node of a panel, and no a posteriori
/// estimate sees it.
///
/// # Errors
/// [`Error::Linalg`] if LAPACK's eigenvalue solver fails on the 20×20 state matrix.
pub fn pole_breaks_hz(vehicle: &crate::vehicle::Vehicle) -> Result<Vec<f64>> {
    use ndarray::Array2;
    use ndarray_linalg::{EigVals, Inverse};
    let (m, c, k) = (vehicle.mass(), vehicle.damping(), vehicle.stiffness());
    let n = m.nrows();
    let mut kc = k.clone();
    for w in 0..WHEELS {
        let d = crate::vehicle::WHEEL_DOF0 + w;
        kc[[d, d]] += vehicle.contact_stiffness();
    }
    let minv = m.inv()?;
    let (mk, mc) = (minv.dot(&kc), minv.dot(c));
    let mut a = Array2::<f64>::zeros((2 * n, 2 * n));
    for i in 0..n {
        a[[i, n + i]] = 1.0;
        for j in 0..n {
            a[[n + i, j]] = -mk[[i, j]];
            a[[n + i, n + j]] = -mc[[i, j]];
        }
    }
    let lambda = a.eigvals()?;
    let mut out = Vec::new();
    for l in lambda.iter().filter(|l| l.im > 0.0) {
        let r = l.norm();
        let zeta = -l.re / r;
        if r.is_finite() && zeta.is_finite() && (0.0..0.05).contains(&zeta) {
            let f = r / (2.0 * PI);
            out.extend((-2..=2).map(|j| f * (1.0 + j as f64 * zeta)));
        }
    }
    out.sort_by(f64::total_cmp);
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

/// The transfer matrix at one node, in f64.
type NodeTransfer = [[Complex64; WHEELS]; super::OUTPUTS];

/// The rule on a panel `[fa, fb]` from its five nodes: the halves' value and
/// `|whole − halves|`, per integrand.
type Judge<'a> = dyn Fn(&[NodeTransfer; 5], f64, f64) -> (Vec<f64>, Vec<f64>) + 'a;

/// What one (possibly refined) initial panel gives: per integrand its value and estimated
/// error, the solves it took and the declined frequencies.
struct PanelSum {
    value: Vec<f64>,
    error: Vec<f64>,
    solves: usize,
    fallbacks: Vec<Fallback>,
}

/// Variances of the PEM PSDs of `model` at `speed` (m/s) under `spectrum`, by the adaptive
/// Filon quadrature of the module documentation with the default [`Accuracy`] at initial
/// panel density `density`; see [`variances_to`].
///
/// # Errors
/// As [`variances_to`].
pub fn variances<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    bands: &[BandVariance],
    density: f64,
    parallel: bool,
) -> Result<Variances> {
    variances_to(
        model,
        spectrum,
        speed,
        bands,
        &Accuracy::with_density(density),
        parallel,
    )
}

/// Variances of the PEM PSDs of `model` at `speed` (m/s) under `spectrum`, by the Filon
/// quadrature of the module documentation, one per request of `bands`, each with an estimate
/// of its error, refined until every estimate is within `accuracy`'s tolerance or its solves
/// run out (see [`Variances::converged`]).
///
/// # Refinement
/// Every initial panel ([`panels`], breaking at the spectrum's jumps and at the vehicle's
/// lightly damped poles, [`pole_breaks_hz`]) is evaluated at five nodes; its error estimate is
/// `|whole − halves|` per integrand. A panel whose estimate exceeds its share of the tolerance
/// — `2 · tolerance · V_q · ln(b/a) / ln(hi_q/lo_q)` for every request `q` over it, `V_q` the
/// request's current value — is bisected, and so are its halves, depth first, until each piece
/// is within its share; the shares add up to the tolerance. Rounds repeat while the refined
/// values leave some request outside its tolerance. The solves left after the initial panels
/// are shared equally among the panels a round refines (so the result does not depend on the
/// number of threads).
///
/// In parallel over fixed chunks of panels when `parallel`; bit-identical to serial.
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad speed, response, band, density or tolerance; a
/// numerical failure at the first frequency (in ascending order) that fails.
pub fn variances_to<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    bands: &[BandVariance],
    accuracy: &Accuracy,
    parallel: bool,
) -> Result<Variances> {
    crate::error::positive("speed", speed)?;
    accuracy.validate()?;
    for b in bands {
        b.response.validate()?;
    }
    let spans: Vec<(f64, f64)> = bands.iter().map(|b| (b.f_lo_hz, b.f_hi_hz)).collect();
    let mut breaks = crate::stats::breakpoints_hz(spectrum, speed);
    breaks.extend(pole_breaks_hz(model.vehicle())?);
    let panels = panels(&spans, &breaks, accuracy.density)?;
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
    // each request covers a contiguous range of panels (its edges are panel ends)
    let ranges: Vec<(usize, usize)> = bands
        .iter()
        .map(|b| {
            let i0 = panels.partition_point(|p| p.0 < b.f_lo_hz);
            let i1 = panels.partition_point(|p| p.1 <= b.f_hi_hz);
            (i0, i1)
        })
        .collect();
    let lags = model.lags(speed);
    let taus: [f64; 6] = PAIRS.map(|(j, k)| lags[j] - lags[k]);
    let transfer = |f_hz: f64, fallbacks: &mut Vec<Fallback>| -> Result<NodeTransfer> {
        let omega = 2.0 * PI * f_hz;
        let (h, rail) = model.transfer_array_unchecked(omega)?;
        let h = h.map(|row| row.map(|z| Complex64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))));
        if h.iter()
            .flatten()
            .all(|z| z.re.is_finite() && z.im.is_finite())
        {
            fallbacks.extend(rail.fallback.map(|reason| Fallback { omega, reason }));
            Ok(h)
        } else {
            Err(Error::NonFinite {
                what: "transfer matrix",
                omega,
            })
        }
    };
    // the rule on [fa, fb] (Hz) with the transfers at its ends and midpoint, per integrand
    let rule = |nodes: [&NodeTransfer; 3], fa: f64, fb: f64, out: &mut [f64]| {
        let wa = 2.0 * PI * fa;
        let wb = 2.0 * PI * fb;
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
        let at = [
            (nodes[0], wa, s[0]),
            (nodes[1], wm, s[1]),
            (nodes[2], wb, s[2]),
        ];
        for (c, (resp, weight)) in out.iter_mut().zip(&integrands) {
            let f: [Factors; 3] = at.map(|(hm, w, st)| {
                let wt = weight.at(w / (2.0 * PI));
                factors(&hm[resp.row()], st * resp.psd_factor(w) * wt)
            });
            let diag = h / 3.0 * (f[0].diag + 4.0 * f[1].diag + f[2].diag);
            let cross: f64 = (0..6)
                .map(|k| {
                    panel(
                        [f[0].cross[k], f[1].cross[k], f[2].cross[k]],
                        rot[k],
                        mom[k],
                        h,
                    )
                    .re
                })
                .sum();
            *c = diag + 2.0 * cross;
        }
    };
    let ni = integrands.len();
    // a panel [fa, fb] with its five nodes: (halves, |whole − halves|) per integrand
    let judge = |n: &[NodeTransfer; 5], fa: f64, fb: f64| -> (Vec<f64>, Vec<f64>) {
        let fm = 0.5 * (fa + fb);
        let mut whole = vec![0.0; ni];
        let mut left = vec![0.0; ni];
        let mut right = vec![0.0; ni];
        rule([&n[0], &n[2], &n[4]], fa, fb, &mut whole);
        rule([&n[0], &n[1], &n[2]], fa, fm, &mut left);
        rule([&n[2], &n[3], &n[4]], fm, fb, &mut right);
        let halves: Vec<f64> = left.iter().zip(&right).map(|(l, r)| l + r).collect();
        let error = whole
            .iter()
            .zip(&halves)
            .map(|(w, h)| (w - h).abs())
            .collect();
        (halves, error)
    };
    // the piece [fa, fb] with its nodes, bisected while some integrand's error exceeds
    // `share[i] · ln(fb/fa)`, within `cap` further solves
    fn refine(
        judge: &Judge,
        transfer: &dyn Fn(f64, &mut Vec<Fallback>) -> Result<NodeTransfer>,
        n: &[NodeTransfer; 5],
        (fa, fb): (f64, f64),
        share: &[f64],
        cap: &mut usize,
        out: &mut PanelSum,
    ) -> Result<()> {
        let (value, error) = judge(n, fa, fb);
        let within = error
            .iter()
            .zip(share)
            .all(|(&e, &s)| e <= s * (fb / fa).ln());
        if within {
            add(out, &value, &error);
            return Ok(());
        }
        if *cap < 4 || fb - fa < MIN_RELATIVE_WIDTH * fb {
            add(out, &value, &error);
            return Ok(());
        }
        *cap -= 4;
        out.solves += 4;
        let fm = 0.5 * (fa + fb);
        let q = [0.125, 0.375, 0.625, 0.875].map(|t| fa + t * (fb - fa));
        let mut x = Vec::with_capacity(4);
        for f in q {
            x.push(transfer(f, &mut out.fallbacks)?);
        }
        let left = [n[0], x[0], n[1], x[1], n[2]];
        let right = [n[2], x[2], n[3], x[3], n[4]];
        refine(judge, transfer, &left, (fa, fm), share, cap, out)?;
        refine(judge, transfer, &right, (fm, fb), share, cap, out)
    }
    fn add(out: &mut PanelSum, value: &[f64], error: &[f64]) {
        for (o, v) in out.value.iter_mut().zip(value) {
            *o += v;
        }
        for (o, e) in out.error.iter_mut().zip(error) {
            *o += e;
        }
    }
    // one initial panel, evaluated at its five nodes (its left node given, when known), then
    // refined within `cap` solves against `share` (None: not refined)
    let evaluate = |index: usize,
                    left: Option<NodeTransfer>,
                    share: Option<&[f64]>,
                    mut cap: usize|
     -> Result<(PanelSum, NodeTransfer)> {
        let (fa, fb) = panels[index];
        let mut out = PanelSum {
            value: vec![0.0; ni],
            error: vec![0.0; ni],
            solves: 0,
            fallbacks: Vec::new(),
        };
        let first = match left {
            Some(h) => h,
            None => {
                out.solves += 1;
                transfer(fa, &mut out.fallbacks)?
            }
        };
        let mut n = [first; 5];
        for (k, t) in [0.25, 0.5, 0.75, 1.0].into_iter().enumerate() {
            let f = if k == 3 { fb } else { fa + t * (fb - fa) };
            n[k + 1] = transfer(f, &mut out.fallbacks)?;
        }
        out.solves += 4;
        match share {
            None => {
                let (value, error) = judge(&n, fa, fb);
                add(&mut out, &value, &error);
            }
            Some(share) => refine(&judge, &transfer, &n, (fa, fb), share, &mut cap, &mut out)?,
        }
        Ok((out, n[4]))
    };
    // the initial panels, in fixed chunks (each chunk's first node solved once, then every
    // panel's right node is the next one's left)
    let chunks = panels.len().div_ceil(CHUNK);
    let parts = crate::parallel::try_map(chunks, parallel, |c| -> Result<Vec<PanelSum>> {
        let mut left = None;
        let mut sums = Vec::with_capacity(CHUNK);
        for index in c * CHUNK..((c + 1) * CHUNK).min(panels.len()) {
            let (s, right) = evaluate(index, left.take(), None, 0)?;
            left = Some(right);
            sums.push(s);
        }
        Ok(sums)
    })?;
    let mut sums: Vec<PanelSum> = parts.into_iter().flatten().collect();
    let mut solves: usize = sums.iter().map(|s| s.solves).sum();
    // the requests' values and errors from the panels' sums, in panel order
    let totals = |sums: &[PanelSum]| -> (Vec<f64>, Vec<f64>) {
        let mut v = vec![0.0; bands.len()];
        let mut e = vec![0.0; bands.len()];
        for (q, &(i0, i1)) in ranges.iter().enumerate() {
            for s in &sums[i0..i1] {
                v[q] += s.value[which[q]];
                e[q] += s.error[which[q]];
            }
        }
        (v, e)
    };
    let allowed = |v: f64| 2.0 * accuracy.tolerance * v.abs();
    for _ in 0..MAX_ROUNDS {
        let (v, e) = totals(&sums);
        if v.iter().zip(&e).all(|(&v, &e)| e <= allowed(v)) {
            break;
        }
        // each panel's share of the tolerance per unit ln f, per integrand: the least over the
        // requests that cover it
        let mut share = vec![vec![f64::INFINITY; ni]; panels.len()];
        for (q, &(i0, i1)) in ranges.iter().enumerate() {
            if i0 >= i1 {
                continue;
            }
            let span = (panels[i1 - 1].1 / panels[i0].0).ln();
            let s = allowed(v[q]) / span;
            for row in &mut share[i0..i1] {
                row[which[q]] = row[which[q]].min(s);
            }
        }
        let todo: Vec<usize> = (0..panels.len())
            .filter(|&p| {
                let w = (panels[p].1 / panels[p].0).ln();
                sums[p]
                    .error
                    .iter()
                    .zip(&share[p])
                    .any(|(&e, &s)| e > s * w)
            })
            .collect();
        if todo.is_empty() {
            // every panel within its share, yet a request outside: rounding at the level of
            // the tolerance; no refinement changes it
            break;
        }
        let left = accuracy.max_solves.saturating_sub(solves);
        // a refined panel is evaluated afresh: its five nodes, then what its share needs
        let cap = (left / todo.len()).saturating_sub(5);
        if left / todo.len() < 9 {
            break;
        }
        let redone = crate::parallel::try_map(todo.len(), parallel, |t| {
            evaluate(todo[t], None, Some(&share[todo[t]]), cap).map(|r| r.0)
        })?;
        for (&p, s) in todo.iter().zip(redone) {
            solves += s.solves;
            sums[p] = s;
        }
    }
    let (values, errors) = totals(&sums);
    let converged = values.iter().zip(&errors).all(|(&v, &e)| e <= allowed(v));
    let mut fallbacks: Vec<Fallback> = sums.into_iter().flat_map(|s| s.fallbacks).collect();
    fallbacks.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    fallbacks.dedup_by(|a, b| a.omega.to_bits() == b.omega.to_bits());
    Ok(Variances {
        values,
        errors,
        tolerance: accuracy.tolerance,
        converged,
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
