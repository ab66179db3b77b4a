//! Rail models beyond the paper's Euler–Bernoulli beam: Rayleigh (rotary inertia `ρI`) and
//! Timoshenko (shear flexibility `1/κGA` and rotary inertia), as finite elements and as the
//! exact dynamic stiffness of a span.
//!
//! # The beam equations
//! With the cross-section rotation θ, bending moment `M = EI θ'` and shear force
//! `V = κGA (w' − θ)`, harmonic motion at ω obeys
//! ```text
//!   V' = −ρA ω² w,    M' = −V − ρI ω² θ
//! ```
//! (Timoshenko; Rayleigh is `κGA → ∞`, so `θ = w'`; Euler–Bernoulli adds `ρI = 0`). Waves
//! `e^{s x}` satisfy the dispersion relation
//! ```text
//!   EI s⁴ + (EI ρA/κGA + ρI) ω² s² + ρA ω² (ρI ω²/κGA − 1) = 0,
//! ```
//! and a simply supported span of length `l` has the natural frequencies where `s = iπn/l`
//! solves it ([`simply_supported_hz`]).
//!
//! # The finite element
//! [`element_matrices`]: the two-node element of Friedman & Kosmatka (1993), whose
//! interdependent cubic/quadratic interpolation solves the static Timoshenko equations exactly
//! and so has no shear locking; with `φ = 12 EI / (κGA l_e²)`,
//! ```text
//!   K = EI / ((1 + φ) l³) [12  6l  −12  6l; 6l (4+φ)l²  −6l (2−φ)l²; …],
//! ```
//! and consistent translational and rotary mass matrices from the same shape functions
//! ([`element_shape`]). At `φ = 0`, `ρI = 0` it is the Hermite element of the paper.
//!
//! # The exact span
//! [`exact_span_stiffness`]: the dynamic stiffness `f = D(ω) q` between the end dofs
//! `q = (w_0, θ_0, w_l, θ_l)` and end forces `f = (−V(0), −M(0), V(l), M(l))`, from the
//! closed-form solution between the nodes — the four waves `e^{s x}` (each growing wave
//! referred to the far end so that no exponential overflows), or, where the span is short
//! against the wavelengths (`|s| l < 1.5`), the series of the span's transfer matrix
//! `e^{A l}`, whose terms then fall fast and do not cancel, reduced by Cayley–Hamilton to four
//! scalar polynomials ([`SpanAtFrequency`]). Exact at every frequency; damping
//! multiplies `EI` and `κGA` by the track's factor.

// 4×4 matrices indexed by row and column, as numerical codes do
#![allow(clippy::needless_range_loop)]

use crate::linalg::small::{lu_solve, mul4};
use crate::scalar::c64;

/// The beam theory of the rail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum RailModel {
    /// Bending only (the paper).
    #[default]
    EulerBernoulli,
    /// Bending and rotary inertia `ρI`.
    Rayleigh,
    /// Bending, shear flexibility `1/κGA` and rotary inertia `ρI`.
    Timoshenko,
}

/// How a span of rail is discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum RailElement {
    /// `elements_per_span` finite elements ([`element_matrices`]; the paper: one).
    #[default]
    Finite,
    /// The exact dynamic stiffness of the span ([`exact_span_stiffness`]).
    Exact,
}

/// The rail's section properties as a beam theory sees them (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailSection {
    /// Bending stiffness `EI`, N·m².
    pub bending_stiffness: f64,
    /// Mass per length `ρA`, kg/m.
    pub mass_per_length: f64,
    /// Shear stiffness `κGA`, N; `None` for no shear flexibility (Euler–Bernoulli, Rayleigh).
    pub shear_stiffness: Option<f64>,
    /// Rotary inertia per length `ρI`, kg·m (0 for Euler–Bernoulli).
    pub rotary_inertia: f64,
}

impl RailSection {
    /// The section of `model` with these properties (the shear stiffness and rotary inertia
    /// are dropped where the model has none).
    pub fn new(
        model: RailModel,
        bending_stiffness: f64,
        mass_per_length: f64,
        shear_stiffness: f64,
        rotary_inertia: f64,
    ) -> Self {
        let (shear, rot) = match model {
            RailModel::EulerBernoulli => (None, 0.0),
            RailModel::Rayleigh => (None, rotary_inertia),
            RailModel::Timoshenko => (Some(shear_stiffness), rotary_inertia),
        };
        Self {
            bending_stiffness,
            mass_per_length,
            shear_stiffness: shear,
            rotary_inertia: rot,
        }
    }

    /// `φ = 12 EI / (κGA l²)` of an element of length `l` (0 without shear flexibility).
    pub fn shear_parameter(&self, l: f64) -> f64 {
        match self.shear_stiffness {
            Some(kga) => 12.0 * self.bending_stiffness / (kga * l * l),
            None => 0.0,
        }
    }
}

/// Stiffness and consistent mass of the Friedman–Kosmatka element of length `l`, dofs
/// `(w1, θ1, w2, θ2)` (module documentation).
pub fn element_matrices(s: &RailSection, l: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let ph = s.shear_parameter(l);
    let ei = s.bending_stiffness;
    let kf = ei / ((1.0 + ph) * l.powi(3));
    let k = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, (4.0 + ph) * l * l, -6.0 * l, (2.0 - ph) * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, (2.0 - ph) * l * l, -6.0 * l, (4.0 + ph) * l * l],
    ]
    .map(|r| r.map(|v| v * kf));
    let p2 = ph * ph;
    let ma = s.mass_per_length * l / (210.0 * (1.0 + ph).powi(2));
    let (a, b, c, d) = (
        70.0 * p2 + 147.0 * ph + 78.0,
        (35.0 * p2 + 77.0 * ph + 44.0) * l / 4.0,
        35.0 * p2 + 63.0 * ph + 27.0,
        (35.0 * p2 + 63.0 * ph + 26.0) * l / 4.0,
    );
    let (e, f) = (
        (7.0 * p2 + 14.0 * ph + 8.0) * l * l / 4.0,
        (7.0 * p2 + 14.0 * ph + 6.0) * l * l / 4.0,
    );
    let mt = [[a, b, c, -d], [b, e, d, -f], [c, d, a, -b], [-d, -f, -b, e]];
    let mr = s.rotary_inertia / (30.0 * (1.0 + ph).powi(2) * l);
    let (g, h, i, j) = (
        36.0,
        (3.0 - 15.0 * ph) * l,
        (10.0 * p2 + 5.0 * ph + 4.0) * l * l,
        (5.0 * p2 - 5.0 * ph - 1.0) * l * l,
    );
    let mrot = [[g, h, -g, h], [h, i, -h, j], [-g, -h, g, -h], [h, j, -h, i]];
    let mut m = [[0.0; 4]; 4];
    for r in 0..4 {
        for q in 0..4 {
            m[r][q] = ma * mt[r][q] + mr * mrot[r][q];
        }
    }
    (k, m)
}

/// The element's displacement shape functions at `xi ∈ [0, l]` (the deflection there is
/// `N(ξ)ᵀ (w1, θ1, w2, θ2)`); Hermite's at `φ = 0`.
pub fn element_shape(s: &RailSection, xi: f64, l: f64) -> [f64; 4] {
    let ph = s.shear_parameter(l);
    let x = xi / l;
    let (x2, x3) = (x * x, x * x * x);
    let f = 1.0 / (1.0 + ph);
    [
        f * (2.0 * x3 - 3.0 * x2 - ph * x + 1.0 + ph),
        f * l * (x3 - (2.0 + 0.5 * ph) * x2 + (1.0 + 0.5 * ph) * x),
        f * (-2.0 * x3 + 3.0 * x2 + ph * x),
        f * l * (x3 - (1.0 - 0.5 * ph) * x2 - 0.5 * ph * x),
    ]
}

/// The natural frequency (Hz) of mode `n` (≥ 1) of a simply supported span of length `l`
/// (the pinned–pinned frequency for `l` the sleeper spacing): the smaller root ω² of the
/// dispersion relation at `s = iπn/l`, undamped.
pub fn simply_supported_hz(s: &RailSection, l: f64, n: u32) -> f64 {
    let k = std::f64::consts::PI * f64::from(n) / l;
    let (ei, ra, ri) = (s.bending_stiffness, s.mass_per_length, s.rotary_inertia);
    let g = s.shear_stiffness.map_or(0.0, |kga| 1.0 / kga);
    // (ρA ρI g) Ω² − (EI ρA g k² + ρI k² + ρA) Ω + EI k⁴ = 0, Ω = ω²
    let (a, b, c) = (
        ra * ri * g,
        ei * ra * g * k * k + ri * k * k + ra,
        ei * k.powi(4),
    );
    let w2 = if a == 0.0 {
        c / b
    } else {
        // the smaller root, without cancellation
        2.0 * c / (b + (b * b - 4.0 * a * c).sqrt())
    };
    w2.sqrt() / (2.0 * std::f64::consts::PI)
}

/// The four wavenumbers `s` (1/m) of the beam at `omega` (rad/s) with the stiffnesses
/// multiplied by `eta` (the damping factor): the roots of the dispersion relation, in pairs
/// `±s`.
pub fn wavenumbers(s: &RailSection, omega: f64, eta: c64) -> [c64; 4] {
    let z = scaled_roots(s, 1.0, omega, eta);
    let r = [z[0].sqrt(), z[1].sqrt()];
    [r[0], -r[0], r[1], -r[1]]
}

/// The two roots `ŝ²` of the nondimensional dispersion relation of a span of length `l`
/// (`ŝ = s l`): `ŝ⁴ + (γλ + ε ρ̂) ŝ² + ε λ (ρ̂ γ − 1) = 0`, `λ = ρA ω² l⁴/EI`,
/// `ρ̂ = ρI ω² l²/EI`, `γ = EI/(κGA η l²)`, `ε = 1/η`.
fn scaled_roots(s: &RailSection, l: f64, omega: f64, eta: c64) -> [c64; 2] {
    roots_of(scaled(s, l, omega, eta))
}

/// The coefficients `(b, c)` of the nondimensional dispersion relation `ŝ⁴ + b ŝ² + c = 0`
/// (`b = γλ + ερ̂`, `c = ελ(ρ̂γ − 1)`), from the scaled parameters `(λ, ρ̂, γ, ε)`: also the
/// Cayley–Hamilton relation `Â⁴ = −bÂ² − cI` of the span's state matrix.
#[inline(always)]
fn dispersion((lam, rho, gam, eps): (c64, c64, c64, c64)) -> (c64, c64) {
    (gam * lam + eps * rho, eps * lam * (rho * gam - 1.0))
}

/// [`scaled_roots`] from the scaled parameters `(λ, ρ̂, γ, ε)`.
#[inline(always)]
fn roots_of(sc: (c64, c64, c64, c64)) -> [c64; 2] {
    let (b, c) = dispersion(sc);
    let disc = (b * b - c * 4.0).sqrt();
    // the larger root first, the other from the product (no cancellation)
    let q = if (b.conj() * disc).re >= 0.0 {
        -(b + disc) * 0.5
    } else {
        -(b - disc) * 0.5
    };
    if q == c64::new(0.0, 0.0) {
        [c64::new(0.0, 0.0), c64::new(0.0, 0.0)]
    } else {
        [q, c / q]
    }
}

#[inline(always)]
fn scaled(s: &RailSection, l: f64, omega: f64, eta: c64) -> (c64, c64, c64, c64) {
    let ei = s.bending_stiffness;
    let w2 = omega * omega;
    let lam = c64::new(s.mass_per_length * w2 * l.powi(4) / ei, 0.0);
    let rho = c64::new(s.rotary_inertia * w2 * l * l / ei, 0.0);
    let gam = match s.shear_stiffness {
        Some(kga) => c64::new(ei / (kga * l * l), 0.0) / eta,
        None => c64::new(0.0, 0.0),
    };
    (lam, rho, gam, c64::new(1.0, 0.0) / eta)
}

/// Inverse of a 4×4 complex matrix (`None` if singular): LU with partial pivoting of
/// `[A | I]` by the project's stack kernel.
#[inline(always)]
fn inv4(a: [[c64; 4]; 4]) -> Option<[[c64; 4]; 4]> {
    let one = c64::new(1.0, 0.0);
    let mut aug: [[c64; 8]; 4] = std::array::from_fn(|i| {
        std::array::from_fn(|j| match j {
            0..=3 => a[i][j],
            _ if j - 4 == i => one,
            _ => c64::new(0.0, 0.0),
        })
    });
    if !lu_solve::<c64, 4, 8>(&mut aug) {
        return None;
    }
    Some(std::array::from_fn(|i| {
        std::array::from_fn(|j| aug[i][4 + j])
    }))
}

/// `Σ_k a_k b_k` of four terms, written out (the iterator sum is not inlined in the hot path).
#[inline(always)]
fn dot4(a: [c64; 4], b: [c64; 4]) -> c64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// The exact dynamic stiffness of a span of length `l` at `omega` (rad/s, ≥ 0), its
/// stiffnesses multiplied by `eta` (1 undamped, `e^{iν}` hysteretic), in the physical units of
/// [`element_matrices`] (N/m, N, N·m): `f = D q` (module documentation). `None` where the span
/// clamped at both ends resonates (D does not exist there).
pub fn exact_span_stiffness(
    s: &RailSection,
    l: f64,
    omega: f64,
    eta: c64,
) -> Option<[[c64; 4]; 4]> {
    Some(SpanAtFrequency::new(s, l, omega, eta)?.stiffness())
}

/// The span's dynamic shape functions at `xi ∈ [0, l]` (m): the deflection there under end
/// displacements `q = (w_0, θ_0, w_l, θ_l)` is `N(ξ)ᵀ q`, at `omega` with the stiffnesses times
/// `eta` (the exact span's counterpart of [`element_shape`]; by reciprocity also the end forces
/// that a unit point load at ξ puts on the clamped span's ends). `None` at a resonance of the
/// clamped span.
pub fn span_shape(s: &RailSection, l: f64, xi: f64, omega: f64, eta: c64) -> Option<[c64; 4]> {
    let p = SpanAtFrequency::new(s, l, omega, eta)?.point(xi);
    finite(&p.shape).then_some(p.shape)
}

/// The span clamped at both ends: the deflection at `x` (m) under a unit point force at `xi`
/// (both in `[0, l]`), m/N. `None` at a resonance of the clamped span.
pub fn clamped_span_receptance(
    s: &RailSection,
    l: f64,
    x: f64,
    xi: f64,
    omega: f64,
    eta: c64,
) -> Option<c64> {
    let span = SpanAtFrequency::new(s, l, omega, eta)?;
    let g = span.clamped(&span.point(x), &span.point(xi));
    finite(&[g]).then_some(g)
}

#[inline(always)]
fn finite(z: &[c64]) -> bool {
    z.iter().all(|z| z.re.is_finite() && z.im.is_finite())
}

/// Most terms of each half (even and odd powers) of the span's transfer-matrix series (the
/// series regime needs at most 12: `1.5²³/23! ≈ 4e-19`).
const HALF_TERMS: usize = 12;

/// `e^{Âx̂} = Σ_k α_k(x̂) Â^k` by its reduced powers: `Âⁿ/n! = Σ_k q_nk Â^k`, where an even n
/// has only `k = 0, 2` and an odd n only `k = 1, 3`, so `α_0, α_2` are polynomials in `x̂²` and
/// `α_1, α_3` are `x̂` times such.
#[derive(Debug, Clone, Copy)]
struct Series {
    /// `(q_{2j,0}, q_{2j,2})`.
    even: [[c64; 2]; HALF_TERMS],
    /// `(q_{2j+1,1}, q_{2j+1,3})`.
    odd: [[c64; 2]; HALF_TERMS],
    /// Terms kept in each half.
    m: usize,
}

impl Series {
    /// From `Â⁴ = −b Â² − c I`, for `|ŝ| ≤ smax` (the terms fall as `smaxⁿ/n!`).
    #[inline(always)]
    fn new(b: c64, c: c64, smax: f64) -> Self {
        let zero = c64::new(0.0, 0.0);
        let mut out = Self {
            even: [[zero; 2]; HALF_TERMS],
            odd: [[zero; 2]; HALF_TERMS],
            m: HALF_TERMS,
        };
        out.even[0] = [c64::new(1.0, 0.0), zero];
        let mut p = [c64::new(1.0, 0.0), zero, zero, zero];
        let mut bound = 1.0;
        for n in 1..2 * HALF_TERMS {
            let f = 1.0 / n as f64;
            p = [-c * p[3] * f, p[0] * f, (p[1] - b * p[3]) * f, p[2] * f];
            if n % 2 == 0 {
                out.even[n / 2] = [p[0], p[2]];
            } else {
                out.odd[n / 2] = [p[1], p[3]];
            }
            bound *= smax * f;
            // both halves complete up to n, and the rest below 1e-18 of the leading terms
            if n % 2 == 1 && n >= 5 && bound < 1e-18 {
                out.m = n / 2 + 1;
                break;
            }
        }
        out
    }

    /// `α_k(x̂)`, k = 0..4 (Horner in `x̂²`).
    #[inline(always)]
    fn alpha(&self, x: f64) -> [c64; 4] {
        let y = x * x;
        let (mut e, mut o) = (self.even[self.m - 1], self.odd[self.m - 1]);
        for j in (0..self.m - 1).rev() {
            e = [e[0] * y + self.even[j][0], e[1] * y + self.even[j][1]];
            o = [o[0] * y + self.odd[j][0], o[1] * y + self.odd[j][1]];
        }
        [e[0], o[0] * x, e[1], o[1] * x]
    }
}

/// The exact span at one frequency: the work every point shares (the dispersion roots, the
/// span's transfer matrix or its wave basis, the stiffness) done once, so that the shape
/// functions and the clamped response of a point cost a few exponentials
/// ([`point`](Self::point), [`clamped`](Self::clamped)). On the stack; no allocation.
///
/// In the state `y = (w, θ̂ = θl, M̂ = M l²/EI, V̂ = V l³/EI)` over `x̂ = x/l`, `y' = Â y`,
/// in two regimes (module documentation):
/// - **series** (`|ŝ| < 1.5`): `e^{Âx̂} = Σ_k α_k(x̂) Â^k` (k < 4) by Cayley–Hamilton,
///   `Â⁴ = −b Â² − c I` with `b = γλ + ερ̂`, `c = ελ(ρ̂γ − 1)` (the dispersion relation), the
///   `α_k` polynomials in `x̂` from the reduced powers `Âⁿ/n!`: terms that fall fast, do not
///   cancel, and give the statics exactly at ω = 0. A unit load at ξ̂ is a jump `−l³/EI` in
///   `V̂`; with both ends clamped, the moment and shear at 0 follow from `w(1) = θ(1) = 0`.
/// - **waves**: of each pair `±r`, the decaying (undamped: outgoing) member ρ referred to
///   `x̂ = 0` and the growing one `−ρ` referred to `x̂ = 1`, so that no exponential exceeds 1;
///   the clamped response is the infinite beam's (decaying waves from the load) less the
///   homogeneous solution with its end values.
#[derive(Debug, Clone, Copy)]
pub struct SpanAtFrequency {
    l: f64,
    /// `l³/EI`: the state's `V̂` per newton.
    p_hat: f64,
    d: [[c64; 4]; 4],
    form: Form,
}

// the series variant is the larger, and the one of most frequencies: boxing it would cost
// an allocation per frequency
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum Form {
    Series {
        /// The reduced series of `e^{Âx̂}`.
        q: Series,
        /// `γ`: row 0 of `Â` is `(0, 1, 0, γ)` and its column 3 `(γ, 0, −1, 0)`.
        gam: c64,
        /// Row 0 of `Â²` and `Â³`.
        row0: [[c64; 4]; 2],
        /// Column 3 of `Â²` and `Â³`.
        col3: [[c64; 4]; 2],
        /// Rows 0, 1 (the displacements) of `T(1)`.
        t1u: [[c64; 4]; 2],
        /// Per unit end displacement `e_k`: the state at 0, `(u0, p0)`.
        y0: [[c64; 4]; 4],
        /// `T_up(1)⁻¹`.
        tup_inv: [[c64; 2]; 2],
    },
    Waves {
        /// The decaying member ρ of each pair.
        rho: [c64; 2],
        /// `θ̂` of the waves `ρ₀` and `ρ₁` with `w = 1`.
        theta: [c64; 2],
        /// `B⁻¹`, `B` the end displacements `(w0, θ̂0, w1, θ̂1)` of the waves
        /// `ρ₀, −ρ₀, ρ₁, −ρ₁`.
        binv: [[c64; 4]; 4],
        /// The infinite beam: `w(x̂) = Σ_k amp_k e^{ρ_k |x̂|}`, `θ̂ = ± Σ_k amp_k θ̂_k e^{ρ_k|x̂|}`.
        amp: [c64; 2],
        /// `e^{ρ_k}`, across the span.
        across: [c64; 2],
    },
}

/// A point of a span at one frequency ([`SpanAtFrequency::point`]).
#[derive(Debug, Clone, Copy)]
pub struct SpanPoint {
    /// `x̂ = x/l`.
    x: f64,
    /// The shape functions `N(x)` (physical units, as [`span_shape`]).
    shape: [c64; 4],
    /// Series: row 0 of `T(x̂)` in `[0..4]`, the clamped state `p0` of a unit load here in
    /// `[4..6]`. Waves: the infinite beam's `(w, θ)` at `−x` and at `l − x` in `[0..4]`.
    aux: [c64; 6],
}

impl SpanPoint {
    /// The shape functions at the point: the deflection there is `N(x)ᵀ q` (physical units).
    pub fn shape(&self) -> [c64; 4] {
        self.shape
    }
}

impl SpanAtFrequency {
    /// The span of length `l` (m) of section `s` at `omega` (rad/s, ≥ 0), stiffnesses times
    /// `eta`. `None` where the span clamped at both ends resonates or `D` is not finite.
    #[inline(always)]
    pub fn new(s: &RailSection, l: f64, omega: f64, eta: c64) -> Option<Self> {
        let sc = scaled(s, l, omega, eta);
        let (lam, _, gam, eps) = sc;
        let z = roots_of(sc);
        let smax = z[0].norm_sqr().max(z[1].norm_sqr()).sqrt().sqrt();
        let ei = s.bending_stiffness;
        let zero = c64::new(0.0, 0.0);
        let (dh, form) = if smax < 1.5 {
            // Cayley–Hamilton: Â⁴ = −b Â² − c I
            let (b, c) = dispersion(sc);
            let q = Series::new(b, c, smax);
            let a = state_matrix(sc);
            let mut pw = [[[zero; 4]; 4]; 4];
            for i in 0..4 {
                pw[0][i][i] = c64::new(1.0, 0.0);
            }
            pw[1] = a;
            pw[2] = state_times(sc, &a);
            pw[3] = state_times(sc, &pw[2]);
            let alpha = q.alpha(1.0);
            // T(1) = α₀I + α₁Â + α₂Â² + α₃Â³, with I and Â sparse
            let mut t: [[c64; 4]; 4] = std::array::from_fn(|i| {
                std::array::from_fn(|j| alpha[2] * pw[2][i][j] + alpha[3] * pw[3][i][j])
            });
            for (i, j) in [(0, 1), (0, 3), (1, 2), (2, 1), (2, 3), (3, 0)] {
                t[i][j] += alpha[1] * a[i][j];
            }
            for (i, row) in t.iter_mut().enumerate() {
                row[i] += alpha[0];
            }
            let (y0, tup_inv) = initial_states(&t)?;
            let mut d = [[zero; 4]; 4];
            for (k, y) in y0.iter().enumerate() {
                let p1 = [dot4(t[2], *y), dot4(t[3], *y)];
                d[0][k] = -y[3];
                d[1][k] = -y[2];
                d[2][k] = p1[1];
                d[3][k] = p1[0];
            }
            let row0 = [pw[2][0], pw[3][0]];
            let col3 = [2, 3].map(|k| std::array::from_fn(|r| pw[k][r][3]));
            let t1u = [t[0], t[1]];
            (
                d,
                Form::Series {
                    q,
                    gam,
                    row0,
                    col3,
                    t1u,
                    y0,
                    tup_inv,
                },
            )
        } else {
            // the decaying (undamped: outgoing, Im < 0) member of each pair
            let rho_k = z.map(|zk| {
                let r = zk.sqrt();
                if (r.re > 0.0 && r.re * r.re > 1e-28 * r.norm_sqr()) || r.im >= 0.0 {
                    -r
                } else {
                    r
                }
            });
            // (θ̂, M̂, V̂) of the wave e^{s x̂} with w = 1
            let part = |sj: c64| {
                let v = -lam / sj;
                let th = sj - gam * v;
                [th, sj * th / eps, v]
            };
            let parts = [
                part(rho_k[0]),
                part(-rho_k[0]),
                part(rho_k[1]),
                part(-rho_k[1]),
            ];
            let one = c64::new(1.0, 0.0);
            let e = rho_k.map(|r| r.exp());
            // the values at x̂ = 0 and 1: ρ referred to 0, −ρ to 1
            let ends = [(one, e[0]), (e[0], one), (one, e[1]), (e[1], one)];
            let mut bm = [[zero; 4]; 4];
            let mut f = [[zero; 4]; 4];
            for j in 0..4 {
                let ((e0, e1), [th, m, v]) = (ends[j], parts[j]);
                bm[0][j] = e0;
                bm[1][j] = th * e0;
                bm[2][j] = e1;
                bm[3][j] = th * e1;
                f[0][j] = -v * e0;
                f[1][j] = -m * e0;
                f[2][j] = v * e1;
                f[3][j] = m * e1;
            }
            let binv = inv4(bm)?;
            // the infinite beam: θ(0+) = 0 and V̂(0+) = −P̂/2
            let (t1, t2, v1, v2) = (parts[0][0], parts[2][0], parts[0][2], parts[2][2]);
            let det = t1 * v2 - t2 * v1;
            if det == c64::new(0.0, 0.0) || det.re.is_nan() || det.im.is_nan() {
                return None;
            }
            let rhs = c64::new(-0.5 * l.powi(3) / ei, 0.0);
            (
                mul4(&f, &binv),
                Form::Waves {
                    rho: rho_k,
                    theta: [t1, t2],
                    binv,
                    amp: [-t2 * rhs / det, t1 * rhs / det],
                    across: e,
                },
            )
        };
        // f = S_f D̂ S_q q with q̂ = (w, θ l), f̂ = f ./ (EI/l³, EI/l², EI/l³, EI/l²)
        let sf = [ei / l.powi(3), ei / (l * l), ei / l.powi(3), ei / (l * l)];
        let sq = [1.0, l, 1.0, l];
        let d: [[c64; 4]; 4] =
            std::array::from_fn(|i| std::array::from_fn(|j| dh[i][j] * (sf[i] * sq[j])));
        d.iter().all(|r| finite(r)).then_some(Self {
            l,
            p_hat: l.powi(3) / ei,
            d,
            form,
        })
    }

    /// The dynamic stiffness `D` (physical units, as [`exact_span_stiffness`]).
    pub fn stiffness(&self) -> [[c64; 4]; 4] {
        self.d
    }

    /// The point at `xi ∈ [0, l]` (m): its shape functions and what its clamped response needs.
    #[inline(always)]
    pub fn point(&self, xi: f64) -> SpanPoint {
        let x = xi / self.l;
        let sq = [1.0, self.l, 1.0, self.l];
        let mut aux = [c64::new(0.0, 0.0); 6];
        let nh: [c64; 4] = match &self.form {
            Form::Series {
                q,
                gam,
                row0,
                col3,
                t1u,
                y0,
                tup_inv,
            } => {
                // α_k(x̂), and α_k(−x̂) from the same polynomials (odd ones change sign)
                let a = q.alpha(x);
                let am = [a[0], -a[1], a[2], -a[3]];
                // row 0 of I and Â are (1, 0, 0, 0) and (0, 1, 0, γ)
                let mut row: [c64; 4] =
                    std::array::from_fn(|c| a[2] * row0[0][c] + a[3] * row0[1][c]);
                row[0] += a[0];
                row[1] += a[1];
                row[3] += a[1] * *gam;
                // a unit load at x̂, both ends clamped: p0 = −T_up(1)⁻¹ T(1 − x̂)_{u,V̂} j, with
                // T(1 − x̂) = T(1) T(−x̂) (a factor ≤ e^{2|ŝ|} < 20 of cancellation at most)
                let back = series_col3(am, *gam, col3);
                let col = [dot4(t1u[0], back), dot4(t1u[1], back)];
                let r = [col[0] * -self.p_hat, col[1] * -self.p_hat];
                aux[..4].copy_from_slice(&row);
                aux[4] = -(tup_inv[0][0] * r[0] + tup_inv[0][1] * r[1]);
                aux[5] = -(tup_inv[1][0] * r[0] + tup_inv[1][1] * r[1]);
                // y0[k] = (e_k, p0) for k < 2 and (0, p0) otherwise
                std::array::from_fn(|k| {
                    let p = row[2] * y0[k][2] + row[3] * y0[k][3];
                    if k < 2 {
                        row[k] + p
                    } else {
                        p
                    }
                })
            }
            Form::Waves {
                rho,
                theta,
                binv,
                amp,
                across,
            } => {
                let e1 = rho.map(|r| (r * x).exp());
                // e^{ρ(1−x̂)} = e^{ρ}/e^{ρx̂} where neither underflows (Re ρ > −600), else
                // its own exponential
                let e2: [c64; 2] = std::array::from_fn(|k| {
                    if rho[k].re > -600.0 {
                        across[k] / e1[k]
                    } else {
                        (rho[k] * (1.0 - x)).exp()
                    }
                });
                let phi = [e1[0], e2[0], e1[1], e2[1]];
                let l = self.l;
                aux[0] = amp[0] * e1[0] + amp[1] * e1[1];
                aux[1] = -(amp[0] * theta[0] * e1[0] + amp[1] * theta[1] * e1[1]) / l;
                aux[2] = amp[0] * e2[0] + amp[1] * e2[1];
                aux[3] = (amp[0] * theta[0] * e2[0] + amp[1] * theta[1] * e2[1]) / l;
                std::array::from_fn(|k| dot4(phi, [binv[0][k], binv[1][k], binv[2][k], binv[3][k]]))
            }
        };
        SpanPoint {
            x,
            shape: std::array::from_fn(|k| nh[k] * sq[k]),
            aux,
        }
    }

    /// The deflection (m) at `obs` under a unit point force at `load`, both ends of the span
    /// clamped (m/N; as [`clamped_span_receptance`]).
    #[inline(always)]
    pub fn clamped(&self, obs: &SpanPoint, load: &SpanPoint) -> c64 {
        match &self.form {
            Form::Series { q, gam, col3, .. } => {
                let mut g = obs.aux[2] * load.aux[4] + obs.aux[3] * load.aux[5];
                if obs.x > load.x {
                    g += series_col3(q.alpha(obs.x - load.x), *gam, col3)[0] * -self.p_hat;
                }
                g
            }
            Form::Waves { rho, amp, .. } => {
                let d = (obs.x - load.x).abs();
                let inf = if d == 0.0 {
                    amp[0] + amp[1]
                } else {
                    amp[0] * (rho[0] * d).exp() + amp[1] * (rho[1] * d).exp()
                };
                inf - dot4(
                    obs.shape,
                    [load.aux[0], load.aux[1], load.aux[2], load.aux[3]],
                )
            }
        }
    }
}

/// Column 3 of `T = Σ_k a_k Â^k` (the state under a unit `V̂` at 0) from the `α_k` in `a`:
/// column 3 of `I` and `Â` are `(0, 0, 0, 1)` and `(γ, 0, −1, 0)`, those of `Â²`, `Â³` in
/// `col3`.
#[inline(always)]
fn series_col3(a: [c64; 4], gam: c64, col3: &[[c64; 4]; 2]) -> [c64; 4] {
    let mut c: [c64; 4] = std::array::from_fn(|r| a[2] * col3[0][r] + a[3] * col3[1][r]);
    c[0] += a[1] * gam;
    c[2] -= a[1];
    c[3] += a[0];
    c
}

/// The unit end displacements `q̂ = e_k` as `(u0, u1)`, `u = (w, θ̂)`.
#[inline(always)]
fn unit_ends(k: usize) -> ([c64; 2], [c64; 2]) {
    let (z, o) = (c64::new(0.0, 0.0), c64::new(1.0, 0.0));
    match k {
        0 => ([o, z], [z, z]),
        1 => ([z, o], [z, z]),
        2 => ([z, z], [o, z]),
        _ => ([z, z], [z, o]),
    }
}

/// In the series regime, the span's transfer matrix `T = e^{Â}` gives, for each unit end
/// displacement `e_k`, the initial state `y0 = (u0, p0)` with `p0 = T_up⁻¹ (u1 − T_uu u0)`
/// (`u = (w, θ̂)`, `p = (M̂, V̂)`), and `T_up⁻¹`. `None` where `T_up` is singular (a
/// clamped-span resonance).
#[allow(clippy::type_complexity)]
#[inline(always)]
fn initial_states(t: &[[c64; 4]; 4]) -> Option<([[c64; 4]; 4], [[c64; 2]; 2])> {
    let det = t[0][2] * t[1][3] - t[0][3] * t[1][2];
    let rd = c64::new(1.0, 0.0) / det;
    if det == c64::new(0.0, 0.0) || !(rd.re.is_finite() && rd.im.is_finite()) {
        return None;
    }
    let inv = [[t[1][3] * rd, -t[0][3] * rd], [-t[1][2] * rd, t[0][2] * rd]];
    let y0 = std::array::from_fn(|k| {
        let (u0, u1) = unit_ends(k);
        let r = [
            u1[0] - t[0][0] * u0[0] - t[0][1] * u0[1],
            u1[1] - t[1][0] * u0[0] - t[1][1] * u0[1],
        ];
        [
            u0[0],
            u0[1],
            inv[0][0] * r[0] + inv[0][1] * r[1],
            inv[1][0] * r[0] + inv[1][1] * r[1],
        ]
    });
    Some((y0, inv))
}

/// The nondimensional state matrix `Â` of the span.
#[inline(always)]
fn state_matrix((lam, rho, gam, eps): (c64, c64, c64, c64)) -> [[c64; 4]; 4] {
    let (z, o) = (c64::new(0.0, 0.0), c64::new(1.0, 0.0));
    [
        [z, o, z, gam],
        [z, z, eps, z],
        [z, -rho, z, -o],
        [-lam, z, z, z],
    ]
}

/// `Â B` for the sparse `Â` of [`state_matrix`] (two entries per row at most).
#[inline(always)]
fn state_times((lam, rho, gam, eps): (c64, c64, c64, c64), b: &[[c64; 4]; 4]) -> [[c64; 4]; 4] {
    std::array::from_fn(|j| match j {
        0 => std::array::from_fn(|c| b[1][c] + gam * b[3][c]),
        1 => std::array::from_fn(|c| eps * b[2][c]),
        2 => std::array::from_fn(|c| -rho * b[1][c] - b[3][c]),
        _ => std::array::from_fn(|c| -lam * b[0][c]),
    })
}

/// A rail span as the exact element between a cell's faces (for
/// [`crate::periodic::PeriodicCell::with_exact_span`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactRailSpan {
    /// The rail's section.
    pub section: RailSection,
    /// The span's length, m.
    pub length: f64,
}

impl crate::periodic::ExactSpan for ExactRailSpan {
    fn stiffness(&self, omega: f64, eta: c64) -> Option<[[c64; 4]; 4]> {
        exact_span_stiffness(&self.section, self.length, omega, eta)
    }
    fn shape(&self, x: f64, omega: f64, eta: c64) -> Option<[c64; 4]> {
        span_shape(&self.section, self.length, x, omega, eta)
    }
    fn clamped(&self, x: f64, xi: f64, omega: f64, eta: c64) -> Option<c64> {
        clamped_span_receptance(&self.section, self.length, x, xi, omega, eta)
    }
    fn evaluate(
        &self,
        omega: f64,
        eta: c64,
        xs: &[f64],
        pairs: &[(usize, usize)],
        shapes: &mut [[c64; 4]],
        clamped: &mut [c64],
    ) -> Option<[[c64; 4]; 4]> {
        // compiled for the baseline and for AVX2 (bit-identical, see `crate::isa`)
        crate::isa::dispatch(
            #[inline(always)]
            || {
                // the points' shared data on the stack (beyond MAX points, recomputed per
                // pair)
                let span = SpanAtFrequency::new(&self.section, self.length, omega, eta)?;
                // each point once; a point's own pairs (o = l, the usual case) at once, the
                // pairs of two points (two wheels in one span) from the points computed again
                for (k, (&x, n)) in xs.iter().zip(shapes.iter_mut()).enumerate() {
                    let p = span.point(x);
                    *n = p.shape;
                    for (g, _) in clamped
                        .iter_mut()
                        .zip(pairs)
                        .filter(|(_, &(o, l))| o == k && l == k)
                    {
                        *g = span.clamped(&p, &p);
                    }
                }
                for (g, &(o, l)) in clamped.iter_mut().zip(pairs).filter(|(_, &(o, l))| o != l) {
                    *g = span.clamped(&span.point(xs[o]), &span.point(xs[l]));
                }
                let ok = shapes.iter().all(|n| finite(n)) && finite(clamped);
                ok.then_some(span.d)
            },
        )
    }
}
