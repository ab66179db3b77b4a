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
//! Here each smooth factor `g(ω)` — `S̃ Σ_j |H_rj|²` and the `W(W − 1)/2` cross factors
//! `S̃ H_rj H̄_rk`, `j < k` (six for the paper's four wheelsets) — is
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
//!
//! # Any vehicle
//! The method is written once, for any source of `W ≥ 1` lagged transfers: the paper's
//! [`CoupledModel`] (`W = 4`, [`variances_to`], responses [`Response`]) and any
//! [`VehicleTrackModel`] — a [`LinearVehicle`] or a train on the symplectic, pattern, FEM or
//! rigid track ([`variances_of`], responses [`VehicleResponse`]: a named output, a contact
//! force or the rail under a contact). Its panels break at the lightly damped poles of the
//! vehicle on its contact springs ([`pole_breaks_hz`], [`vehicle_pole_breaks_hz`]: at most
//! [`max_pole_breaks`]`(n)` for `n` dofs). The work per node is the `W` transfers of each row
//! used and `W(W − 1)/2` cross factors per integrand; a leaf keeps `5 · W` complex numbers per
//! row ([`MAX_OPEN_BYTES`]).

use super::{CoupledModel, Fallback, Response, VehicleTrackModel, WHEELS};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::scalar::{to_f64, Field};
use crate::vehicle::LinearVehicle;
use ndarray::Array2;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Panels per parallel chunk: fixed, so that the summation order (and the result, to the bit)
/// does not depend on the number of threads.
const CHUNK: usize = 64;

/// One variance to compute: `∫_{f_lo}^{f_hi} w(f) S_r(f) df` of `response`, with `S` the
/// one-sided PEM PSD (the same number as `∫ w S(ω) dω` per rad/s). The response is a
/// [`Response`] of the paper's [`CoupledModel`] ([`variances_to`]) or a [`VehicleResponse`] of
/// a [`VehicleTrackModel`] ([`variances_of`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandVariance<R = Response> {
    /// The response.
    pub response: R,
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

impl<R> BandVariance<R> {
    /// The unweighted variance of `response` over `[f_lo_hz, f_hi_hz]` (Hz).
    pub fn new(response: R, f_lo_hz: f64, f_hi_hz: f64) -> Self {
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
    /// refinement together (default [`DEFAULT_MAX_SOLVES`]). Refinement, worst piece first,
    /// stops there and the result says whether it converged ([`Variances::converged`]); the
    /// initial panels are always evaluated.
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
    /// pieces of `|whole-piece rule − the two half-piece rules|`, the value being the halves'.
    /// Where the integrand is resolved this overstates the error of the halves (about 8–16× for
    /// smooth factors); it does not see a feature that falls between every node of a panel,
    /// which is why panels also break at the lightly damped poles ([`pole_breaks_hz`]).
    pub errors: Vec<f64>,
    /// The relative tolerance on σ that was asked for.
    pub tolerance: f64,
    /// Whether every estimated error is within the tolerance (`errors[q] ≤ 2 · tolerance ·
    /// values[q]`); false when refinement ran out of solves ([`Accuracy::max_solves`]) or of
    /// memory for its open pieces ([`MAX_OPEN_BYTES`]), or reached the narrowest panel, with
    /// the sums still outside. (Out of solves, the sums may already be within: the pieces still
    /// open are then over their own shares but not the requests over the tolerance, and the
    /// result is converged.) When false, `errors` are the estimates refinement reached, not
    /// bounds: the solves went to the worst pieces first, but a piece not yet refined can hide
    /// a peak between its nodes that its estimate does not see. Measured on the undamped
    /// track (ν = 0, 0.5–350 Hz, 100 km/h, stopped at 3e3–1.5e4 of the 3.5e4 solves it takes),
    /// the actual σ errors against the converged result were 0.005–0.85 of the estimates
    /// (under the former refinement, which shared each round's solves equally among its
    /// panels, up to 10 times the estimates).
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
/// [`PanelEdges::count`] counts them without building them.
///
/// # Errors
/// [`Error::InvalidParameter`] for a band that is not `0 < lo < hi`, finite, or a density
/// outside `[0.01, 100]`.
pub fn panels(bands: &[(f64, f64)], breaks_hz: &[f64], density: f64) -> Result<Vec<(f64, f64)>> {
    Accuracy::with_density(density).validate()?;
    let edges = PanelEdges::new(bands, breaks_hz)?;
    let width = panel_width(density);
    let mut out = Vec::new();
    for (w, &ln_ratio) in edges.edges.windows(2).zip(&edges.ln_ratios) {
        let (a, b) = (w[0], w[1]);
        let n = panels_between(ln_ratio, width);
        let r = ln_ratio / n as f64;
        let mut lo = a;
        for i in 1..=n {
            let hi = if i == n { b } else { a * (r * i as f64).exp() };
            out.push((lo, hi));
            lo = hi;
        }
    }
    Ok(out)
}

/// The largest natural log of `hi / lo` of an initial panel at `density` (`4ρ`, `ρ = 0.002 /
/// density`).
fn panel_width(density: f64) -> f64 {
    4.0 * 0.002 / density
}

/// The number of initial panels between two neighbouring edges `a < b` of [`panels`], with
/// `ln_ratio = ln(b / a)` and `width` the [`panel_width`]: at least one.
fn panels_between(ln_ratio: f64, width: f64) -> usize {
    (ln_ratio / width).ceil().max(1.0) as usize
}

/// The number of frequencies the quadrature solves for `panels` initial panels: five nodes a
/// panel, the first shared with the panel before it in its chunk of 64 (the chunks are solved
/// apart, in parallel).
pub fn initial_nodes(panels: usize) -> usize {
    4 * panels + panels.div_ceil(CHUNK)
}

/// The error of [`PanelEdges::count`] for a further break `x` below the one before it.
fn not_ascending(x: f64) -> Error {
    Error::InvalidParameter {
        name: "extra_hz",
        value: x,
        allowed: "ascending",
    }
}

/// The edges of the initial panels of [`panels`] for some `bands` and fixed breaks (a
/// vehicle's [`pole_breaks_hz`]): the band edges and the breaks inside their span, ascending,
/// each once, with `ln(b / a)` of each pair of neighbours. [`PanelEdges::count`] then counts
/// the panels with further breaks (the spectrum's jumps at a speed,
/// [`crate::stats::breakpoint_hz`]) at any density, without building them: no allocation, one
/// division per interval and one logarithm per interval a further break splits.
///
/// ```
/// use railvib::coupled::filon::{panels, PanelEdges};
/// let bands = [(0.5, 100.0), (20.0, 40.0)];
/// let edges = PanelEdges::new(&bands, &[3.1, 7.0])?;
/// let n = edges.count([1.2, 7.0, 300.0], 0.5)?;
/// assert_eq!(n, panels(&bands, &[1.2, 3.1, 7.0, 7.0, 300.0], 0.5)?.len());
/// # Ok::<(), railvib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PanelEdges {
    /// Ascending, distinct, Hz.
    edges: Vec<f64>,
    /// `ln(edges[i + 1] / edges[i])`.
    ln_ratios: Vec<f64>,
}

impl PanelEdges {
    /// The edges of [`panels`]`(bands, breaks_hz, _)`: every band edge, and every break inside
    /// `(min lo, max hi)` (others, and NaN, are ignored), Hz.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a band that is not `0 < lo < hi`, finite.
    pub fn new(bands: &[(f64, f64)], breaks_hz: &[f64]) -> Result<Self> {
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
        if !edges.is_empty() {
            let (first, last) = edges
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
            edges.extend(breaks_hz.iter().filter(|&&b| b > first && b < last));
            edges.sort_by(f64::total_cmp);
            edges.dedup();
        }
        let ln_ratios = edges.windows(2).map(|w| (w[1] / w[0]).ln()).collect();
        Ok(Self { edges, ln_ratios })
    }

    /// The edges, Hz: ascending, distinct (empty without bands).
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// The number of panels of [`panels`]`(bands, breaks_hz ∪ extra_hz, density)` (`bands`
    /// and `breaks_hz` those of [`PanelEdges::new`]), without building them. `extra_hz` (Hz)
    /// must be ascending; a value outside the bands' span or at an edge adds nothing, a NaN is
    /// ignored, as in [`panels`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `density` outside `[0.01, 100]`, or `extra_hz` for a
    /// value below the one before it.
    pub fn count(&self, extra_hz: impl IntoIterator<Item = f64>, density: f64) -> Result<usize> {
        Accuracy::with_density(density).validate()?;
        let width = panel_width(density);
        // each further break, and whether it is at least the one before it
        let mut previous = f64::NEG_INFINITY;
        let mut extra = extra_hz
            .into_iter()
            .filter(|x| !x.is_nan())
            .map(|x| (x, x >= std::mem::replace(&mut previous, x)))
            .peekable();
        let mut n = 0;
        for (w, &ln_ratio) in self.edges.windows(2).zip(&self.ln_ratios) {
            let (a, b) = (w[0], w[1]);
            // the interval's left edge, or the last further break inside it
            let (mut lo, mut split) = (a, false);
            while let Some((x, ascending)) = extra.next_if(|&(x, _)| x < b) {
                if !ascending {
                    return Err(not_ascending(x));
                }
                if x > lo {
                    n += panels_between((x / lo).ln(), width);
                    (lo, split) = (x, true);
                }
            }
            n += if split {
                panels_between((b / lo).ln(), width)
            } else {
                panels_between(ln_ratio, width)
            };
        }
        // beyond the last edge a break adds nothing, but its order is checked all the same
        if let Some((x, _)) = extra.find(|&(_, ascending)| !ascending) {
            return Err(not_ascending(x));
        }
        Ok(n)
    }
}

/// The most breaks [`pole_breaks_hz`] gives: five for each eigenvalue with a positive
/// imaginary part of the real `2n × 2n` state matrix, at most `n` =
/// [`VEHICLE_DOFS`](crate::vehicle::VEHICLE_DOFS) of them. For a [`LinearVehicle`] of `n` dofs
/// see [`max_pole_breaks`].
pub const MAX_POLE_BREAKS: usize = max_pole_breaks(crate::vehicle::VEHICLE_DOFS);

/// The most breaks [`pole_breaks_hz`] or [`vehicle_pole_breaks_hz`] gives for a vehicle of
/// `dofs` dofs: `5 · dofs` (five per eigenvalue of positive imaginary part of the `2n × 2n`
/// state matrix, at most `n` of them).
pub const fn max_pole_breaks(dofs: usize) -> usize {
    5 * dofs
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
    let mut kc = vehicle.stiffness().clone();
    for w in 0..WHEELS {
        let d = crate::vehicle::WHEEL_DOF0 + w;
        kc[[d, d]] += vehicle.contact_stiffness();
    }
    state_pole_breaks(vehicle.mass(), vehicle.damping(), &kc)
}

/// The breaks of [`pole_breaks_hz`] for any [`LinearVehicle`] (a train too): the lightly
/// damped poles of `M ẍ + C ẋ + (K + E K_h Eᵀ) x = 0`, every contact spring `k_j` on its dof
/// over a rigid rail ([`LinearVehicle::stiffness_on_contacts`]), by the same rule:
/// `ζ < 0.05` gives breaks at `f_n (1 + k ζ)`, `k = −2 … 2`. At most
/// [`max_pole_breaks`]`(n)`, ascending. The paper's vehicle as data
/// ([`crate::vehicle::layouts::paper`]) gives the breaks of [`pole_breaks_hz`].
///
/// Near-coincident poles (alike wheelsets, identical cars of a train) give breaks a few ulps
/// apart, each taken by [`panels`] as an edge (the paper's four wheelsets already do): a
/// panel that narrow costs its four solves and is never refined.
///
/// # Errors
/// [`Error::Linalg`] if `M` cannot be inverted or LAPACK's eigenvalue solver fails on the
/// `2n × 2n` state matrix.
pub fn vehicle_pole_breaks_hz(vehicle: &LinearVehicle) -> Result<Vec<f64>> {
    state_pole_breaks(
        vehicle.mass(),
        vehicle.damping(),
        &vehicle.stiffness_on_contacts(),
    )
}

/// The breaks at the lightly damped eigenvalues of the state matrix of `M ẍ + C ẋ + K x = 0`.
fn state_pole_breaks(m: &Array2<f64>, c: &Array2<f64>, kc: &Array2<f64>) -> Result<Vec<f64>> {
    use ndarray_linalg::{EigVals, Inverse};
    let n = m.nrows();
    let minv = m.inv()?;
    let (mk, mc) = (minv.dot(kc), minv.dot(c));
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

/// The smooth factors of one response at one node, times `scale` (the spectrum, the
/// response's PSD factor and the weight): writes `S̃ H_j H̄_k` of each pair `(j, k)` of
/// `pairs` into `cross` and returns `S̃ Σ_j |H_j|²`.
#[inline]
fn factors(h: &[Complex64], scale: f64, pairs: &[(usize, usize)], cross: &mut [Complex64]) -> f64 {
    for (c, &(j, k)) in cross.iter_mut().zip(pairs) {
        *c = h[j] * h[k].conj() * scale;
    }
    scale * h.iter().map(|z| z.norm_sqr()).sum::<f64>()
}

/// The rows of the transfer matrix at one node that the integrands use (in f64, in the order
/// of the integrands' first use), row after row, `W` entries each: what a leaf keeps of each
/// of its nodes.
type Node = Vec<Complex64>;

/// Leaves bisected per step of the refinement, at most: the worst open ones, their
/// `4 · BATCH` new nodes solved together (in parallel when asked). Fixed, so that the result
/// (to the bit) does not depend on the number of threads.
const BATCH: usize = 32;

/// The most memory the open (unresolved) leaves of a refinement may hold, bytes (each keeps
/// its five nodes, `5 · 16 · W` bytes per transfer row the integrands use for `W` inputs:
/// 320 for the paper's four wheelsets, 2560 for a train of 32). Refinement that would
/// hold more stops there, as when its solves run out, and the result says it has not converged.
pub const MAX_OPEN_BYTES: usize = 128 << 20;

/// A piece of an initial panel that is not (yet) within its share of the tolerance: its ends
/// (Hz), its five nodes, per integrand the halves' rule and `|whole − halves|`, and its
/// priority, the largest ratio of its error to its share when it was made.
struct Leaf {
    key: f64,
    fa: f64,
    fb: f64,
    panel: usize,
    nodes: [Node; 5],
    value: Vec<f64>,
    error: Vec<f64>,
}

impl Leaf {
    /// `ln(fb/fa)`.
    fn width(&self) -> f64 {
        (self.fb / self.fa).ln()
    }
}

impl PartialEq for Leaf {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for Leaf {}

impl PartialOrd for Leaf {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Leaf {
    /// The worst first; of two as bad, the lower in frequency.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.key
            .total_cmp(&other.key)
            .then_with(|| other.fa.total_cmp(&self.fa))
    }
}

/// The requests' running sums during refinement: what the folded (resolved) leaves add up to,
/// and the value and logarithmic width of the open ones.
struct Ledger<'a> {
    /// Per request, the initial panels it covers.
    ranges: &'a [(usize, usize)],
    /// Per request, its integrand.
    which: &'a [usize],
    /// Per request, `ln(hi/lo)` of its panels.
    spans: Vec<f64>,
    tolerance: f64,
    folded_value: Vec<f64>,
    folded_error: Vec<f64>,
    open_value: Vec<f64>,
    open_width: Vec<f64>,
}

impl<'a> Ledger<'a> {
    fn new(
        ranges: &'a [(usize, usize)],
        which: &'a [usize],
        panels: &[(f64, f64)],
        tolerance: f64,
    ) -> Self {
        let spans: Vec<f64> = ranges
            .iter()
            .map(|&(i0, i1)| {
                if i0 < i1 {
                    (panels[i1 - 1].1 / panels[i0].0).ln()
                } else {
                    0.0
                }
            })
            .collect();
        let n = ranges.len();
        Self {
            ranges,
            which,
            open_width: spans.clone(),
            spans,
            tolerance,
            folded_value: vec![0.0; n],
            folded_error: vec![0.0; n],
            open_value: vec![0.0; n],
        }
    }

    fn covers(&self, q: usize, panel: usize) -> bool {
        (self.ranges[q].0..self.ranges[q].1).contains(&panel)
    }

    /// The tolerance on request `q`'s variance, `2 · tolerance · |V_q|`, with its current value.
    fn allowed(&self, q: usize) -> f64 {
        2.0 * self.tolerance * (self.folded_value[q] + self.open_value[q]).abs()
    }

    /// The largest ratio of the errors of a piece of initial panel `panel`, `width = ln(b/a)`
    /// wide, to its shares of the tolerance, over the requests that cover it (at most 1: the
    /// piece is resolved). Its share of request `q` is the lesser of its part of the whole
    /// tolerance, `allowed_q · width / span_q`, and its part of what the folded pieces have
    /// left of it, `(allowed_q − folded_q) · width / open_q`: the first is the share of the
    /// rule before, the second makes the folded errors add up to at most `allowed_q` however
    /// the value moves while the rest is refined.
    fn ratio(&self, panel: usize, width: f64, error: &[f64]) -> f64 {
        let mut worst = 0.0f64;
        for q in (0..self.ranges.len()).filter(|&q| self.covers(q, panel)) {
            let e = error[self.which[q]];
            if e == 0.0 {
                continue;
            }
            let allowed = self.allowed(q);
            let fair = allowed * width / self.spans[q];
            // the open width is a running difference: never below the piece's own
            let left = (allowed - self.folded_error[q]) * (width / self.open_width[q].max(width));
            let share = fair.min(left);
            worst = worst.max(if share > 0.0 {
                e / share
            } else {
                f64::INFINITY
            });
        }
        worst
    }

    /// Adds `sign · value` of a piece of `panel` to the open values.
    fn open(&mut self, panel: usize, value: &[f64], sign: f64) {
        for q in 0..self.ranges.len() {
            if self.covers(q, panel) {
                self.open_value[q] += sign * value[self.which[q]];
            }
        }
    }

    /// Moves an open piece into the folded sums.
    fn fold(&mut self, leaf: &Leaf) {
        let width = leaf.width();
        for q in 0..self.ranges.len() {
            if self.covers(q, leaf.panel) {
                let (v, e) = (leaf.value[self.which[q]], leaf.error[self.which[q]]);
                self.folded_value[q] += v;
                self.folded_error[q] += e;
                self.open_value[q] -= v;
                self.open_width[q] -= width;
            }
        }
    }

    /// A new piece: folded if it is within its shares, else kept open with its priority.
    fn offer(&mut self, mut leaf: Leaf, open: &mut std::collections::BinaryHeap<Leaf>) {
        let ratio = self.ratio(leaf.panel, leaf.width(), &leaf.error);
        if ratio <= 1.0 {
            self.fold(&leaf);
        } else {
            leaf.key = ratio;
            open.push(leaf);
        }
    }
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
/// `|whole − halves|` per integrand, its value the halves'. A piece whose estimate is within
/// its share of the tolerance of every request `q` over it — the lesser of
/// `2 · tolerance · V_q · ln(b/a) / ln(hi_q/lo_q)`, `V_q` the request's current value, and its
/// part `ln(b/a) / (open log-width of q)` of what the resolved pieces leave of `2 · tolerance ·
/// V_q` — is resolved: its value and error are added to the request's sums and its nodes
/// dropped. The others are open, in a priority queue keyed by their error over their share.
/// Refinement is global and worst first: the worst open pieces (up to 32 at a time, their four
/// new nodes each solved together) are bisected, each half keeping three of the five nodes,
/// until no piece is open (then every request is within its tolerance) or the solves
/// ([`Accuracy::max_solves`]) or the memory for open pieces ([`MAX_OPEN_BYTES`]) run out; the
/// pieces still open are then added as they are. A piece narrower than `1e-11` of its
/// frequency is added as it is.
///
/// Memory: the initial panels' nodes until they are classified, then only the open pieces —
/// at most `MAX_OPEN_BYTES` (each `5 · 16 · W` bytes per transfer row the integrands use, 320
/// for the paper's four wheelsets, plus its values).
///
/// In parallel over fixed chunks of panels, and over the new nodes of each step, when
/// `parallel`; bit-identical to serial. The same method as [`variances_of`] (one code for any
/// number of lagged inputs).
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad speed, response, band, density or tolerance; a
/// numerical failure at a frequency (of the initial panels, the first in ascending order that
/// fails; of a refinement step, the first in ascending order of that step).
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
    let requests: Vec<Request> = bands
        .iter()
        .map(|b| Request {
            integrand: Integrand {
                row: b.response.row(),
                scale: Scale::of(b.response),
                weight: b.weight,
            },
            f_lo_hz: b.f_lo_hz,
            f_hi_hz: b.f_hi_hz,
        })
        .collect();
    quadrature(model, spectrum, speed, &requests, accuracy, parallel)
}

/// Variances of the PEM PSDs of any vehicle on any track ([`VehicleTrackModel`]: `W ≥ 1`
/// contacts, a train too) at `speed` (m/s) under `spectrum`, one per request of `bands`, each
/// with an estimate of its error: the adaptive Filon quadrature of [`variances_to`] (the same
/// code), with `W` lags `t_j = d_j / V` ([`crate::vehicle::Contact::distance`]) and panels that
/// break at the lightly damped poles of the vehicle ([`vehicle_pole_breaks_hz`]).
///
/// With `H_rj` the transfer from input `j` to the response `r` of a band
/// ([`VehicleResponse`]: a named output of the vehicle, in its unit, or a contact force, N, or
/// the rail's displacement under a contact, m), eqs 9 and 29 for `W` lags are
/// ```text
///   S_r(ω) = S̃(ω) |Σ_j H_rj(ω) e^{−iω t_j}|²
///          = S̃ Σ_j |H_rj|²  +  2 Re Σ_{j<k} S̃ H_rj H̄_rk e^{−iω (t_j − t_k)},
///   σ_r² = ∫_{f_lo}^{f_hi} w(f) S_r df   (per rad/s, one-sided),
/// ```
/// the diagonal sum and the `W(W − 1)/2` cross factors per node, each integrated against
/// its `e^{−iωτ_jk}` exactly per panel (module docs).
///
/// ```
/// use railvib::coupled::filon::{self, Accuracy, BandVariance, VehicleResponse};
/// use railvib::coupled::VehicleTrackModel;
/// use railvib::irregularity::PaperComposite;
/// use railvib::vehicle::layouts::{self, TwoAxleWagonParams};
/// let wagon = layouts::two_axle_wagon(&TwoAxleWagonParams::default())?;
/// let model = VehicleTrackModel::<railvib::c64>::rigid(&wagon);
/// let body = VehicleResponse::named(&wagon, "car-body bounce acceleration")?;
/// let bands = [BandVariance::new(body, 0.5, 20.0)];
/// let v = filon::variances_of(&model, &PaperComposite::new(), 20.0, &bands, &Accuracy::default(), false)?;
/// assert!(v.converged && v.values[0] > 0.0);
/// # Ok::<(), railvib::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidParameter`] naming `speed`, a band edge, `density` or `sigma_tolerance`;
/// [`Error::InvalidInput`] naming `response` for an index beyond the model's outputs or
/// contacts (the message gives the allowed range); a numerical failure at a frequency, as
/// [`variances_to`].
pub fn variances_of<A: Field>(
    model: &VehicleTrackModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    bands: &[BandVariance<VehicleResponse>],
    accuracy: &Accuracy,
    parallel: bool,
) -> Result<Variances> {
    crate::error::positive("speed", speed)?;
    accuracy.validate()?;
    let requests = bands
        .iter()
        .map(|b| {
            Ok(Request {
                integrand: Integrand {
                    row: b.response.row(model.vehicle())?,
                    scale: Scale::One,
                    weight: b.weight,
                },
                f_lo_hz: b.f_lo_hz,
                f_hi_hz: b.f_hi_hz,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    quadrature(model, spectrum, speed, &requests, accuracy, parallel)
}

/// A response of a [`VehicleTrackModel`] whose variance [`variances_of`] computes, in the
/// order of [`VehicleTrackModel::psd`]: the vehicle's outputs, then the contact forces, then
/// the rail under the contacts. Indices from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VehicleResponse {
    /// Output `i` of the vehicle ([`LinearVehicle::outputs`]), in its unit.
    Output(usize),
    /// The force of contact `j`, N (compression positive).
    ContactForce(usize),
    /// The rail's displacement under contact `j`, m.
    RailDisplacement(usize),
}

impl VehicleResponse {
    /// The response called `name`: an output's name ([`crate::vehicle::Output::name`]), or
    /// `contact j force` or `rail displacement at contact j` (j from 1), the names of
    /// [`VehicleTrackModel::psd`].
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `response` when `vehicle` has no response of that name
    /// (the message lists what it has).
    pub fn named(vehicle: &LinearVehicle, name: &str) -> Result<Self> {
        if let Some(i) = vehicle.outputs().iter().position(|o| o.name == name) {
            return Ok(Self::Output(i));
        }
        let w = vehicle.wheels();
        let index = |s: Option<&str>| {
            s.and_then(|j| j.parse::<usize>().ok())
                .filter(|j| (1..=w).contains(j))
        };
        if let Some(j) = index(
            name.strip_prefix("contact ")
                .and_then(|s| s.strip_suffix(" force")),
        ) {
            return Ok(Self::ContactForce(j - 1));
        }
        if let Some(j) = index(name.strip_prefix("rail displacement at contact ")) {
            return Ok(Self::RailDisplacement(j - 1));
        }
        let outputs: Vec<String> = vehicle
            .outputs()
            .iter()
            .map(|o| format!("'{}'", o.name))
            .collect();
        Err(Error::InvalidInput {
            name: "response",
            reason: format!(
                "'{name}' is not a response of this vehicle (allowed: {}, 'contact j force' or 'rail displacement at contact j' for j in 1..={w})",
                outputs.join(", ")
            ),
        })
    }

    /// Its row among the vehicle's outputs, then the `W` forces, then the `W` rail
    /// displacements.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `response` for an index out of range (the message gives
    /// the range).
    pub fn row(&self, vehicle: &LinearVehicle) -> Result<usize> {
        let (n, w) = (vehicle.outputs().len(), vehicle.wheels());
        let (i, count, what, base) = match *self {
            Self::Output(i) => (i, n, "output", 0),
            Self::ContactForce(j) => (j, w, "contact force", n),
            Self::RailDisplacement(j) => (j, w, "rail displacement", n + w),
        };
        if i < count {
            Ok(base + i)
        } else {
            Err(Error::InvalidInput {
                name: "response",
                reason: format!(
                    "{what} {i}: out of range (allowed 0..{count}, indices from 0, for a vehicle of {n} outputs and {w} contacts)"
                ),
            })
        }
    }

    /// Its name, as [`VehicleTrackModel::psd`] names it (`?` for an index out of range).
    pub fn name(&self, vehicle: &LinearVehicle) -> String {
        match *self {
            Self::Output(i) => vehicle
                .outputs()
                .get(i)
                .map_or_else(|| "?".into(), |o| o.name.clone()),
            Self::ContactForce(j) => format!("contact {} force", j + 1),
            Self::RailDisplacement(j) => format!("rail displacement at contact {}", j + 1),
        }
    }
}

/// What the quadrature integrates: the transfers `H_rj(ω)` from `W` irregularity inputs that
/// lag by `t_j = d_j / V`, and where their lightly damped poles are. The paper's
/// [`CoupledModel`] (`W = 4`) and any [`VehicleTrackModel`] implement it; [`quadrature`] is
/// written once against it.
pub(crate) trait LaggedTransfers: Sync {
    /// The number of inputs `W` (≥ 1).
    fn inputs(&self) -> usize;
    /// The inputs' distances behind the reference, `d_j` (m).
    fn distances(&self) -> Vec<f64>;
    /// The panel breaks at the lightly damped poles (Hz).
    fn pole_breaks(&self) -> Result<Vec<f64>>;
    /// Appends the rows `rows` of the transfer at `omega` (rad/s, > 0, validated by the caller)
    /// to `out`, in f64, row after row, `W` entries each; returns why the planned kernel
    /// declined the frequency, when it did.
    ///
    /// # Errors
    /// The model's numerical failure at `omega`; [`Error::NonFinite`] for a transfer not
    /// finite.
    fn transfer_rows(
        &self,
        omega: f64,
        rows: &[usize],
        out: &mut Vec<Complex64>,
    ) -> Result<Option<String>>;
}

fn to_c64<A: Field>(z: A) -> Complex64 {
    Complex64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))
}

impl<A: Field> LaggedTransfers for CoupledModel<A> {
    fn inputs(&self) -> usize {
        WHEELS
    }
    fn distances(&self) -> Vec<f64> {
        self.vehicle().params().wheel_distances().to_vec()
    }
    fn pole_breaks(&self) -> Result<Vec<f64>> {
        pole_breaks_hz(self.vehicle())
    }
    #[inline]
    fn transfer_rows(
        &self,
        omega: f64,
        rows: &[usize],
        out: &mut Vec<Complex64>,
    ) -> Result<Option<String>> {
        let (h, rail) = self.transfer_array_unchecked(omega)?;
        let h: [[Complex64; WHEELS]; super::OUTPUTS] = h.map(|row| row.map(to_c64::<A>));
        if h.iter()
            .flatten()
            .all(|z| z.re.is_finite() && z.im.is_finite())
        {
            for &r in rows {
                out.extend_from_slice(&h[r]);
            }
            Ok(rail.fallback)
        } else {
            Err(Error::NonFinite {
                what: "transfer matrix",
                omega,
            })
        }
    }
}

impl<A: Field> LaggedTransfers for VehicleTrackModel<A> {
    fn inputs(&self) -> usize {
        self.vehicle().wheels()
    }
    fn distances(&self) -> Vec<f64> {
        self.vehicle()
            .contacts()
            .iter()
            .map(|c| c.distance)
            .collect()
    }
    fn pole_breaks(&self) -> Result<Vec<f64>> {
        vehicle_pole_breaks_hz(self.vehicle())
    }
    fn transfer_rows(
        &self,
        omega: f64,
        rows: &[usize],
        out: &mut Vec<Complex64>,
    ) -> Result<Option<String>> {
        // finite, checked by `transfer`
        let t = self.transfer(omega)?;
        let (n, w) = (t.outputs.nrows(), t.forces.nrows());
        for &r in rows {
            let row = if r < n {
                t.outputs.row(r)
            } else if r < n + w {
                t.forces.row(r - n)
            } else {
                t.rail.row(r - n - w)
            };
            out.extend(row.iter().map(|&z| to_c64::<A>(z)));
        }
        Ok(t.fallback)
    }
}

/// The factor on a transfer row's auto-PSD that makes a response of it (as
/// [`Response::psd_factor`]): 1, ω² (velocity), ω⁴ (acceleration), 1/4 (per-wheel force).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scale {
    One,
    OmegaSquared,
    OmegaFourth,
    Quarter,
}

impl Scale {
    fn of(r: Response) -> Self {
        match r {
            Response::Velocity(_) => Scale::OmegaSquared,
            Response::Acceleration(_) => Scale::OmegaFourth,
            Response::WheelForce(_) => Scale::Quarter,
            _ => Scale::One,
        }
    }

    /// The factor at `omega` (rad/s), the same floating-point operations as
    /// [`Response::psd_factor`].
    #[inline]
    fn at(self, omega: f64) -> f64 {
        match self {
            Scale::One => 1.0,
            Scale::OmegaSquared => omega * omega,
            Scale::OmegaFourth => omega.powi(4),
            Scale::Quarter => 0.25,
        }
    }
}

/// One integrand: `weight(f) · scale(ω) · S̃ |Σ_j H_{row,j} e^{−iω t_j}|²`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Integrand {
    row: usize,
    scale: Scale,
    weight: Weight,
}

/// One variance to compute: an integrand over `[f_lo_hz, f_hi_hz]`.
struct Request {
    integrand: Integrand,
    f_lo_hz: f64,
    f_hi_hz: f64,
}

/// Per-call work space of [`rule`]-style evaluations, sized by the number of pairs: the
/// rotations `e^{−iτm}`, the moments `μ_n(τh)`, and the cross factors at the three nodes.
struct Scratch {
    rot: Vec<Complex64>,
    mom: Vec<[Complex64; 3]>,
    cross: Vec<Complex64>,
}

impl Scratch {
    fn new(pairs: usize) -> Self {
        Self {
            rot: vec![Complex64::default(); pairs],
            mom: vec![[Complex64::default(); 3]; pairs],
            cross: vec![Complex64::default(); 3 * pairs],
        }
    }
}

/// The pairs `(j, k)`, `j < k`, of `w` inputs, in lexicographic order.
fn pairs(w: usize) -> Vec<(usize, usize)> {
    (0..w)
        .flat_map(|j| (j + 1..w).map(move |k| (j, k)))
        .collect()
}

/// The adaptive Filon quadrature of [`variances_to`] for any source of lagged transfers
/// (validated speed and accuracy).
fn quadrature<S: LaggedTransfers>(
    source: &S,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    requests: &[Request],
    accuracy: &Accuracy,
    parallel: bool,
) -> Result<Variances> {
    let spans: Vec<(f64, f64)> = requests.iter().map(|b| (b.f_lo_hz, b.f_hi_hz)).collect();
    let mut breaks = crate::stats::breakpoints_hz(spectrum, speed);
    breaks.extend(source.pole_breaks()?);
    let panels = panels(&spans, &breaks, accuracy.density)?;
    // the distinct integrands
    let mut integrands: Vec<Integrand> = Vec::new();
    let which: Vec<usize> = requests
        .iter()
        .map(|b| {
            let key = b.integrand;
            match integrands.iter().position(|q| *q == key) {
                Some(i) => i,
                None => {
                    integrands.push(key);
                    integrands.len() - 1
                }
            }
        })
        .collect();
    // the transfer rows the integrands use, and each integrand's place among them
    let mut rows: Vec<usize> = Vec::new();
    let slot: Vec<usize> = integrands
        .iter()
        .map(|q| match rows.iter().position(|&x| x == q.row) {
            Some(i) => i,
            None => {
                rows.push(q.row);
                rows.len() - 1
            }
        })
        .collect();
    // each request covers a contiguous range of panels (its edges are panel ends)
    let ranges: Vec<(usize, usize)> = requests
        .iter()
        .map(|b| {
            let i0 = panels.partition_point(|p| p.0 < b.f_lo_hz);
            let i1 = panels.partition_point(|p| p.1 <= b.f_hi_hz);
            (i0, i1)
        })
        .collect();
    let w = source.inputs();
    let lags: Vec<f64> = source.distances().iter().map(|d| d / speed).collect();
    let pairs = pairs(w);
    let taus: Vec<f64> = pairs.iter().map(|&(j, k)| lags[j] - lags[k]).collect();
    let np = pairs.len();
    let transfer = |f_hz: f64| -> Result<(Node, Option<Fallback>)> {
        let omega = 2.0 * PI * f_hz;
        let mut node = Vec::with_capacity(rows.len() * w);
        let fell = source.transfer_rows(omega, &rows, &mut node)?;
        Ok((node, fell.map(|reason| Fallback { omega, reason })))
    };
    // the rule on [fa, fb] (Hz) with the transfers at its ends and midpoint, per integrand
    let rule = |nodes: [&Node; 3], fa: f64, fb: f64, out: &mut [f64], sc: &mut Scratch| {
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
        for ((r, m), &tau) in sc.rot.iter_mut().zip(&mut sc.mom).zip(&taus) {
            *r = Complex64::from_polar(1.0, -tau * wm);
            *m = moments(tau * h);
        }
        let at = [
            (nodes[0], wa, s[0]),
            (nodes[1], wm, s[1]),
            (nodes[2], wb, s[2]),
        ];
        for (i, (c, q)) in out.iter_mut().zip(&integrands).enumerate() {
            let mut diag = [0.0; 3];
            for (t, &(hm, om, st)) in at.iter().enumerate() {
                let wt = q.weight.at(om / (2.0 * PI));
                let row = &hm[slot[i] * w..(slot[i] + 1) * w];
                diag[t] = factors(
                    row,
                    st * q.scale.at(om) * wt,
                    &pairs,
                    &mut sc.cross[t * np..(t + 1) * np],
                );
            }
            let d = h / 3.0 * (diag[0] + 4.0 * diag[1] + diag[2]);
            let cross: f64 = (0..np)
                .map(|k| {
                    panel(
                        [sc.cross[k], sc.cross[np + k], sc.cross[2 * np + k]],
                        sc.rot[k],
                        sc.mom[k],
                        h,
                    )
                    .re
                })
                .sum();
            *c = d + 2.0 * cross;
        }
    };
    let ni = integrands.len();
    // a piece [fa, fb] with its five nodes: (halves, |whole − halves|) per integrand
    let judge = |n: &[Node; 5], fa: f64, fb: f64, sc: &mut Scratch| -> (Vec<f64>, Vec<f64>) {
        let fm = 0.5 * (fa + fb);
        let mut whole = vec![0.0; ni];
        let mut left = vec![0.0; ni];
        let mut right = vec![0.0; ni];
        rule([&n[0], &n[2], &n[4]], fa, fb, &mut whole, sc);
        rule([&n[0], &n[1], &n[2]], fa, fm, &mut left, sc);
        rule([&n[2], &n[3], &n[4]], fm, fb, &mut right, sc);
        let halves: Vec<f64> = left.iter().zip(&right).map(|(l, r)| l + r).collect();
        let error = whole
            .iter()
            .zip(&halves)
            .map(|(w, h)| (w - h).abs())
            .collect();
        (halves, error)
    };
    let mut fallbacks: Vec<Fallback> = Vec::new();
    let mut solves = 0;
    // the initial panels, in fixed chunks (each chunk's first node solved once, then every
    // panel's right node is the next one's left)
    let chunks = panels.len().div_ceil(CHUNK);
    let parts = crate::parallel::try_map(chunks, parallel, |c| -> Result<Vec<_>> {
        let mut left: Option<Node> = None;
        let mut out = Vec::with_capacity(CHUNK);
        let mut sc = Scratch::new(np);
        for (index, &(fa, fb)) in panels.iter().enumerate().skip(c * CHUNK).take(CHUNK) {
            let mut found = Vec::new();
            let mut solved = 4;
            let first = match left.take() {
                Some(n) => n,
                None => {
                    solved += 1;
                    let (n, fell) = transfer(fa)?;
                    found.extend(fell);
                    n
                }
            };
            let mut n: [Node; 5] = [first, Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            for (k, t) in [0.25, 0.5, 0.75, 1.0].into_iter().enumerate() {
                let f = if k == 3 { fb } else { fa + t * (fb - fa) };
                let (x, fell) = transfer(f)?;
                found.extend(fell);
                n[k + 1] = x;
            }
            left = Some(n[4].clone());
            let (value, error) = judge(&n, fa, fb, &mut sc);
            let leaf = Leaf {
                key: 0.0,
                fa,
                fb,
                panel: index,
                nodes: n,
                value,
                error,
            };
            out.push((leaf, solved, found));
        }
        Ok(out)
    })?;
    let initial: Vec<Leaf> = parts
        .into_iter()
        .flatten()
        .map(|(leaf, solved, found)| {
            solves += solved;
            fallbacks.extend(found);
            leaf
        })
        .collect();
    let mut ledger = Ledger::new(&ranges, &which, &panels, accuracy.tolerance);
    for leaf in &initial {
        ledger.open(leaf.panel, &leaf.value, 1.0);
    }
    let mut open = std::collections::BinaryHeap::new();
    for leaf in initial {
        ledger.offer(leaf, &mut open);
    }
    let mut sc = Scratch::new(np);
    // a leaf, its five nodes' rows (W entries each) and its values and errors
    let leaf_bytes = std::mem::size_of::<Leaf>()
        + 5 * rows.len() * w * std::mem::size_of::<Complex64>()
        + 2 * ni * std::mem::size_of::<f64>();
    let max_open = MAX_OPEN_BYTES / leaf_bytes;
    loop {
        // each bisection takes four solves and adds at most one open piece
        let take = BATCH
            .min(accuracy.max_solves.saturating_sub(solves) / 4)
            .min(max_open.saturating_sub(open.len()));
        let mut batch: Vec<Leaf> = Vec::with_capacity(take);
        while batch.len() < take {
            let Some(leaf) = open.pop() else { break };
            // within its share by now (the shares move with the values), or too narrow
            if ledger.ratio(leaf.panel, leaf.width(), &leaf.error) <= 1.0
                || leaf.fb - leaf.fa < MIN_RELATIVE_WIDTH * leaf.fb
            {
                ledger.fold(&leaf);
            } else {
                batch.push(leaf);
            }
        }
        if batch.is_empty() {
            break;
        }
        batch.sort_by(|a, b| a.fa.total_cmp(&b.fa));
        let at: Vec<f64> = batch
            .iter()
            .flat_map(|l| [0.125, 0.375, 0.625, 0.875].map(|t| l.fa + t * (l.fb - l.fa)))
            .collect();
        let solved = crate::parallel::try_map(at.len(), parallel, |k| transfer(at[k]))?;
        solves += at.len();
        let mut solved = solved.into_iter().map(|(n, fell)| {
            fallbacks.extend(fell);
            n
        });
        for leaf in batch {
            let x: [Node; 4] = std::array::from_fn(|_| solved.next().unwrap_or_default());
            let [x0, x1, x2, x3] = x;
            let Leaf {
                fa,
                fb,
                panel,
                nodes: [n0, n1, n2, n3, n4],
                value,
                ..
            } = leaf;
            ledger.open(panel, &value, -1.0);
            let fm = 0.5 * (fa + fb);
            for (a, b, nodes) in [
                (fa, fm, [n0, x0, n1, x1, n2.clone()]),
                (fm, fb, [n2, x2, n3, x3, n4]),
            ] {
                let (value, error) = judge(&nodes, a, b, &mut sc);
                ledger.open(panel, &value, 1.0);
                let half = Leaf {
                    key: 0.0,
                    fa: a,
                    fb: b,
                    panel,
                    nodes,
                    value,
                    error,
                };
                ledger.offer(half, &mut open);
            }
        }
    }
    // out of solves or memory: the open pieces as they are
    while let Some(leaf) = open.pop() {
        ledger.fold(&leaf);
    }
    let values = ledger.folded_value;
    let errors = ledger.folded_error;
    let converged = values
        .iter()
        .zip(&errors)
        .all(|(&v, &e)| e <= 2.0 * accuracy.tolerance * v.abs());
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
