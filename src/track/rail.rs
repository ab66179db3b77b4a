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
//! `e^{A l}`, whose terms then fall fast and do not cancel. Exact at every frequency; damping
//! multiplies `EI` and `κGA` by the track's factor.

// 4×4 matrices indexed by row and column, as numerical codes do
#![allow(clippy::needless_range_loop)]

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
    let (lam, rho, gam, eps) = scaled(s, l, omega, eta);
    let b = gam * lam + eps * rho;
    let c = eps * lam * (rho * gam - 1.0);
    let disc = (b * b - c * 4.0).sqrt();
    // the larger root first, the other from the product (no cancellation)
    let q = if (b.conj() * disc).re >= 0.0 {
        -(b + disc) * 0.5
    } else {
        -(b - disc) * 0.5
    };
    if q.norm() == 0.0 {
        [c64::new(0.0, 0.0), c64::new(0.0, 0.0)]
    } else {
        [q, c / q]
    }
}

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

/// Inverse of a 4×4 complex matrix by Gauss–Jordan with partial pivoting (`None` if singular).
fn inv4(a: [[c64; 4]; 4]) -> Option<[[c64; 4]; 4]> {
    let mut m = a;
    let mut inv = [[c64::new(0.0, 0.0); 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = c64::new(1.0, 0.0);
    }
    for k in 0..4 {
        let p = (k..4).max_by(|&i, &j| m[i][k].norm().total_cmp(&m[j][k].norm()))?;
        if m[p][k].norm() == 0.0 || m[p][k].norm().is_nan() {
            return None;
        }
        m.swap(k, p);
        inv.swap(k, p);
        let d = m[k][k];
        for c in 0..4 {
            m[k][c] /= d;
            inv[k][c] /= d;
        }
        for r in 0..4 {
            if r != k {
                let f = m[r][k];
                for c in 0..4 {
                    let (mk, ik) = (m[k][c], inv[k][c]);
                    m[r][c] -= f * mk;
                    inv[r][c] -= f * ik;
                }
            }
        }
    }
    Some(inv)
}

fn mul4(a: &[[c64; 4]; 4], b: &[[c64; 4]; 4]) -> [[c64; 4]; 4] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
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
    let d = nondimensional_span(s, l, omega, eta)?;
    // f = S_f D̂ S_q q with q̂ = (w, θ l), f̂ = f ./ (EI/l³, EI/l², EI/l³, EI/l²)
    let ei = s.bending_stiffness;
    let sf = [ei / l.powi(3), ei / (l * l), ei / l.powi(3), ei / (l * l)];
    let sq = [1.0, l, 1.0, l];
    let out: [[c64; 4]; 4] =
        std::array::from_fn(|i| std::array::from_fn(|j| d[i][j] * (sf[i] * sq[j])));
    out.iter()
        .flatten()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(out)
}

/// The unit end displacements `q̂ = e_k` as `(u0, u1)`, `u = (w, θ̂)`.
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
/// (`u = (w, θ̂)`, `p = (M̂, V̂)`). `None` where `T_up` is singular (a clamped-span resonance).
fn initial_states(t: &[[c64; 4]; 4]) -> Option<[[c64; 4]; 4]> {
    let det = t[0][2] * t[1][3] - t[0][3] * t[1][2];
    if det.norm() == 0.0 || det.norm().is_nan() {
        return None;
    }
    let inv = [
        [t[1][3] / det, -t[0][3] / det],
        [-t[1][2] / det, t[0][2] / det],
    ];
    Some(std::array::from_fn(|k| {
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
    }))
}

/// In the wave regime, the values of each wave at the two ends (a growing one, Re ŝ > 0,
/// referred to the far end so that nothing overflows) and the matrix `B` of end displacements
/// `(w0, θ̂0, w1, θ̂1)` of the waves.
fn end_values(roots: &[c64; 4], parts: &[[c64; 3]; 4]) -> ([(c64, c64); 4], [[c64; 4]; 4]) {
    let one = c64::new(1.0, 0.0);
    let ends: [(c64, c64); 4] = std::array::from_fn(|j| {
        let sj = roots[j];
        if sj.re > 0.0 {
            ((-sj).exp(), one)
        } else {
            (one, sj.exp())
        }
    });
    let mut b = [[c64::new(0.0, 0.0); 4]; 4];
    for j in 0..4 {
        let ((e0, e1), th) = (ends[j], parts[j][0]);
        b[0][j] = e0;
        b[1][j] = th * e0;
        b[2][j] = e1;
        b[3][j] = th * e1;
    }
    (ends, b)
}

/// `D̂` of the span in the state `(w, θ̂ = θ l, M̂ = M l²/EI, V̂ = V l³/EI)` over `x̂ = x/l`:
/// end forces `f̂ = (−V̂0, −M̂0, V̂1, M̂1)` per unit end displacement.
fn nondimensional_span(s: &RailSection, l: f64, omega: f64, eta: c64) -> Option<[[c64; 4]; 4]> {
    let zero = c64::new(0.0, 0.0);
    if short(s, l, omega, eta) {
        let t = series(&state_matrix(s, l, omega, eta), 1.0);
        let y0 = initial_states(&t)?;
        let mut d = [[zero; 4]; 4];
        for (k, y) in y0.iter().enumerate() {
            let p1 = [
                (0..4).map(|c| t[2][c] * y[c]).sum::<c64>(),
                (0..4).map(|c| t[3][c] * y[c]).sum::<c64>(),
            ];
            d[0][k] = -y[3];
            d[1][k] = -y[2];
            d[2][k] = p1[1];
            d[3][k] = p1[0];
        }
        return Some(d);
    }
    let (roots, parts) = waves(s, l, omega, eta);
    let (ends, b) = end_values(&roots, &parts);
    let mut f = [[zero; 4]; 4];
    for j in 0..4 {
        let ((e0, e1), [_, m, v]) = (ends[j], parts[j]);
        f[0][j] = -v * e0;
        f[1][j] = -m * e0;
        f[2][j] = v * e1;
        f[3][j] = m * e1;
    }
    Some(mul4(&f, &inv4(b)?))
}

/// `e^{Â x̂}` by its series (the span short against the wavelengths: `|ŝ| < 1.5`, `x̂ ≤ 1`).
fn series(a: &[[c64; 4]; 4], x: f64) -> [[c64; 4]; 4] {
    let one = c64::new(1.0, 0.0);
    let mut t = [[c64::new(0.0, 0.0); 4]; 4];
    let mut term = t;
    for i in 0..4 {
        t[i][i] = one;
        term[i][i] = one;
    }
    for k in 1..80 {
        term = mul4(&term, a).map(|r| r.map(|v| v * (x / k as f64)));
        let size = term.iter().flatten().map(|v| v.norm()).fold(0.0, f64::max);
        for i in 0..4 {
            for j in 0..4 {
                t[i][j] += term[i][j];
            }
        }
        if size < 1e-18 {
            break;
        }
    }
    t
}

/// The nondimensional state matrix `Â` of the span.
fn state_matrix(s: &RailSection, l: f64, omega: f64, eta: c64) -> [[c64; 4]; 4] {
    let (lam, rho, gam, eps) = scaled(s, l, omega, eta);
    let (z, o) = (c64::new(0.0, 0.0), c64::new(1.0, 0.0));
    [
        [z, o, z, gam],
        [z, z, eps, z],
        [z, -rho, z, -o],
        [-lam, z, z, z],
    ]
}

/// The four roots `ŝ` and, per root, `(θ̂, M̂, V̂)` of its wave with `w = 1`.
fn waves(s: &RailSection, l: f64, omega: f64, eta: c64) -> ([c64; 4], [[c64; 3]; 4]) {
    let (lam, _, gam, eps) = scaled(s, l, omega, eta);
    let z = scaled_roots(s, l, omega, eta);
    let r = [z[0].sqrt(), z[1].sqrt()];
    let roots = [r[0], -r[0], r[1], -r[1]];
    let parts = roots.map(|sj| {
        let v = -lam / sj;
        let th = sj - gam * v;
        [th, sj * th / eps, v]
    });
    (roots, parts)
}

/// True when the span is short against its wavelengths (the series regime).
fn short(s: &RailSection, l: f64, omega: f64, eta: c64) -> bool {
    scaled_roots(s, l, omega, eta)
        .iter()
        .map(|z| z.norm().sqrt())
        .fold(0.0, f64::max)
        < 1.5
}

/// The span's dynamic shape functions at `xi ∈ [0, l]` (m): the deflection there under end
/// displacements `q = (w_0, θ_0, w_l, θ_l)` is `N(ξ)ᵀ q`, at `omega` with the stiffnesses times
/// `eta` (the exact span's counterpart of [`element_shape`]; by reciprocity also the end forces
/// that a unit point load at ξ puts on the clamped span's ends). `None` at a resonance of the
/// clamped span.
pub fn span_shape(s: &RailSection, l: f64, xi: f64, omega: f64, eta: c64) -> Option<[c64; 4]> {
    let x = xi / l;
    let sq = [1.0, l, 1.0, l];
    let n: [c64; 4] = if short(s, l, omega, eta) {
        let a = state_matrix(s, l, omega, eta);
        let y0 = initial_states(&series(&a, 1.0))?;
        let tx = series(&a, x);
        std::array::from_fn(|k| (0..4).map(|c| tx[0][c] * y0[k][c]).sum())
    } else {
        let (roots, parts) = waves(s, l, omega, eta);
        let (_, b) = end_values(&roots, &parts);
        // each wave at x, referred to the end it was referred to in B
        let phi: [c64; 4] = std::array::from_fn(|j| {
            let sj = roots[j];
            if sj.re > 0.0 {
                (sj * (x - 1.0)).exp()
            } else {
                (sj * x).exp()
            }
        });
        let binv = inv4(b)?;
        std::array::from_fn(|k| (0..4).map(|j| phi[j] * binv[j][k]).sum())
    };
    let out: [c64; 4] = std::array::from_fn(|k| n[k] * sq[k]);
    out.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(out)
}

/// The deflection (m) and rotation (rad) at `x` (m) of the infinite uniform beam under a unit
/// point force at 0 (the outgoing, decaying waves), at `omega` with the stiffnesses times
/// `eta`. `None` without a decaying or outgoing pair (ω = 0).
fn infinite_beam(s: &RailSection, l: f64, x: f64, omega: f64, eta: c64) -> Option<(c64, c64)> {
    let (roots, parts) = waves(s, l, omega, eta);
    // for x > 0: the roots with Re ŝ < 0, or on the imaginary axis with Im ŝ < 0 (outgoing)
    let picked: Vec<usize> = (0..4)
        .filter(|&j| {
            let r = roots[j];
            r.re < -1e-14 * r.norm() || (r.re.abs() <= 1e-14 * r.norm() && r.im < 0.0)
        })
        .collect();
    if picked.len() != 2 {
        return None;
    }
    let (j1, j2) = (picked[0], picked[1]);
    // θ(0+) = 0 and V(0+) = −P/2 with P̂ = l³/EI
    let p_hat = l.powi(3) / s.bending_stiffness;
    let (t1, t2, v1, v2) = (parts[j1][0], parts[j2][0], parts[j1][2], parts[j2][2]);
    let det = t1 * v2 - t2 * v1;
    if det.norm() == 0.0 || det.norm().is_nan() {
        return None;
    }
    let rhs = c64::new(-0.5 * p_hat, 0.0);
    // [t1 t2; v1 v2] [A1; A2] = [0; rhs]
    let a1 = -t2 * rhs / det;
    let a2 = t1 * rhs / det;
    let xa = (x / l).abs();
    let (e1, e2) = ((roots[j1] * xa).exp(), (roots[j2] * xa).exp());
    let w = a1 * e1 + a2 * e2;
    let th = (a1 * t1 * e1 + a2 * t2 * e2) / l;
    Some((w, if x < 0.0 { -th } else { th }))
}

/// The span clamped at both ends: the deflection at `x` (m) under a unit point force at `xi`
/// (both in `[0, l]`), m/N — the infinite beam's response less the homogeneous solution with
/// its end values. `None` at a resonance of the clamped span or at ω = 0.
pub fn clamped_span_receptance(
    s: &RailSection,
    l: f64,
    x: f64,
    xi: f64,
    omega: f64,
    eta: c64,
) -> Option<c64> {
    let (g, _) = infinite_beam(s, l, x - xi, omega, eta)?;
    let (w0, t0) = infinite_beam(s, l, -xi, omega, eta)?;
    let (w1, t1) = infinite_beam(s, l, l - xi, omega, eta)?;
    let n = span_shape(s, l, x, omega, eta)?;
    let out = g - (n[0] * w0 + n[1] * t0 + n[2] * w1 + n[3] * t1);
    (out.re.is_finite() && out.im.is_finite()).then_some(out)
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
}
