//! The infinite chain in single precision: the wave split in the scalar type, the
//! ill-conditioned steps in double precision, and a refusal where the two do not agree.
//!
//! # Why
//! Over a grid of the ±90 % envelope of Table 2 (46 080 cases: spacing ×0.1–1.9, EI,
//! supports and rail mass ×0.1–1.9, 1–4 elements or the exact span, Euler–Bernoulli and
//! Timoshenko, 1–3000 Hz, ν 0.05 and 0.2) the route of [`InfiniteChain`] taken wholly in `c32`
//! was beyond 5e-3 of `c64` (relative to the larger driving-point receptance) in 3577 cases,
//! and up to 3.0 (300 Hz, 0.054 m spans of four elements, supports and rail mass ×0.1),
//! without a word; no simple rule on the parameters tells the bad cases from the good ones.
//! Two causes, both measured:
//! - the data: rounding `K` and `M` to `f32` alone and solving in `c64` is beyond 5e-3 in 140
//!   of 648 short-span cases (spacing ×0.1–0.3, supports ×0.1–1, 1–4 elements), up to 1.5:
//!   an `f32` entry `12 EI / l_e³` ≈ 6.5e13 N/m carries an error of ~4e6 N/m, a quarter of a
//!   railpad ×0.1;
//! - the arithmetic: the condensation `D_ff − D_fi D_ii⁻¹ D_if` cancels those entries, and `S`
//!   formed from it and split into waves keeps the rest of the error.
//!
//! # How
//! For a scalar type whose `ε` is above 1e-10 (`c32`), [`PeriodicCell::solve`] takes this
//! route instead:
//!
//! 1. the cell's `D(ω)` is condensed in double precision, from the double-precision `K` and `M`
//!    where the cell keeps them (a [`Track`](crate::track::Track)'s and a pattern's cell:
//!    `PeriodicCell::with_double_data`, crate-internal), else from the scalar type's, promoted
//!    exactly;
//! 2. the condensed blocks, rounded to the scalar type, give `S` and its wave split in the
//!    scalar type (the eigenvalue problem stays in single precision);
//! 3. the semi-infinite stiffnesses `P_a`, `P_b` of that split are the start of Newton's method
//!    on the chain's own equation `P_a = K_aa − K_ab (K_bb + P_a)⁻¹ K_ba` (and its mirror
//!    image for `P_b`), in double precision on the double-precision blocks: each step solves
//!    the Stein equation `δ + W δ T = F(P)`, `W = K_ab (K_bb + P)⁻¹`,
//!    `T = −(K_bb + P)⁻¹ K_ba`, `F(P) = K_aa + K_ab T − P`, as one `n² × n²` system;
//! 4. the loaded cell `(K_ff + diag(P_b, P_a))⁻¹` and the propagators `T_a`, `T_b` are formed
//!    in double precision and rounded to the scalar type, as are the condensed blocks the
//!    receptances read.
//!
//! The answer is returned only if the check of step 3 passes: Newton's last correction is at
//! most [`REFINED_TOLERANCE`] of `‖P‖` (quadratic convergence: the error left is of the order
//! of that correction squared), within [`MAX_NEWTON_STEPS`] steps; and the refined solution is
//! the decaying one, the spectral radius of `T_a` and of `T_b` at most `1 + `[`GROWTH`]
//! (the equation has a solution for every choice of `n` of the `2n` waves, and Newton's method
//! started from a split that took a growing wave for a decaying one can converge to another).
//! Otherwise the chain is refused with [`Error::Precision`], naming the scalar type, the
//! frequency, the measured correction or radius and its bound. What is then left of single
//! precision in the answer is the rounding of accurate matrices to `f32` and the receptances'
//! few products in `f32`. (Step 1 is why a refinement of `P` alone is not enough: with the
//! `f32` data condensed in double precision, 1244 of the 46 080 cases stayed beyond 5e-3.)
//!
//! After the change, the same 46 080 cases: 2 refused (at 3 kHz on 1.03 m exact spans with
//! EI ×0.1: one by this check, Newton's last correction 1.5e-3, one by the wave split's own
//! refusal of a growing right-going wave), none beyond 5e-3, the worst accepted 2.0e-5 from
//! `c64`; the ±50 % grid (12 960 cases, factors 0.5, 1, 1.5): none refused, the worst 2.2e-5.
//!
//! # The other single-precision paths
//! - [`PeriodicCell::solve_by_reduction`] in `c32` condenses the cell in double precision from
//!   the double-precision data, runs the cyclic reduction in double precision (with its own
//!   checks) and rounds the chain. Before, wholly in `c32`, a pattern's receptance (three equal
//!   spans, the same envelope, 1–4 elements, 16 frequencies over 1–3000 Hz, ν 0.05 and 0.2:
//!   80 000 cases) was beyond 5e-3 of `c64` in 12 211 cases, up to 14.1; after, at most 5.7e-5.
//! - The two-dof kernel of the coupled model works in double precision and reads the
//!   double-precision data (its module documentation gives the numbers).
//! - Not refined: [`PeriodicCell::waves`] and [`PeriodicCell::transfer_matrix`] are the
//!   scalar type's own (its data and arithmetic): `c32`'s `P_a` from `waves` was beyond 5e-3
//!   of `c64`'s in 11 505 of 80 000 cases of the envelope, up to 17; [`InfiniteChain::waves`]
//!   after `solve` is the `c32` split of the double-precision condensation, before the Newton
//!   refinement of `P_a`, `P_b` (which the chain's receptances use). The coupled model's
//!   `transfer_26` is formed from that split: in `c32` it was beyond 5e-3 of `c64` in 3312 of
//!   80 000 cases (up to 1.2); use `c64` for these.
//!
//! `c64` keeps the route of [`InfiniteChain`] (its property over the ±90 % envelope against a
//! finite chain holds), at no cost from this module.
//!
//! # Cost
//! One condensation in double instead of single precision, up to [`MAX_NEWTON_STEPS`] Newton
//! steps (each an `n × n` and an `n² × n²` inversion, `n` = 2 for a track) and two `n × n`
//! eigenvalue problems. `benches/core.rs`, group `c32_track_solve` (the paper's track at 80 Hz,
//! on a shared two-core machine): 255 µs with one element per span, 224 µs with four, against
//! 149 µs and 159 µs for `c64` and 115 µs, 119 µs for the `c32` wave split alone (the bulk of
//! the former all-`c32` route). Single precision no longer saves time here; it is kept correct.

use super::*;
use crate::error::{Error, Result};
use crate::linalg::{fro, inv};
use crate::scalar::{c64, re, to_f64, Field};
use ndarray::Array2;
use ndarray_linalg::Eig;

/// The largest Newton correction accepted as the last one, relative to `‖P‖` (Frobenius): its
/// square, the error left in `P`, is far below single precision's `ε`, so that what the check
/// passes is as accurate as the rounding to `f32` of the result.
pub const REFINED_TOLERANCE: f64 = 1e-8;

/// The most Newton steps taken. From a single-precision split accurate to 1e-3 two steps reach
/// 1e-12; six allow a start that is O(1) wrong to converge (quadratic convergence from ‖δ‖ ~ 0.5
/// reaches 1e-8 in five steps) and refuse one that does not.
pub const MAX_NEWTON_STEPS: usize = 6;

/// How far above 1 the spectral radius of a refined propagator may be: undamped propagating
/// waves sit on the unit circle (`|μ| = 1` to about 1e-12 in double precision away from band
/// edges); a growing wave of a damped chain taken for a decaying one is beyond it by the
/// damping's share of `|ln μ|`. (An undamped propagating pair is told apart by the wave split's
/// power flow, which this check does not repeat.)
pub const GROWTH: f64 = 1e-8;

/// Exact promotion of a matrix of the scalar type to `c64`.
fn promote<A: Field>(x: &Array2<A>) -> Array2<c64> {
    x.mapv(|z| c64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im())))
}

/// Rounding of a `c64` matrix to the scalar type.
fn demote<A: Field>(x: &Array2<c64>) -> Array2<A> {
    x.mapv(|z| A::complex(re::<A>(z.re), re::<A>(z.im)))
}

/// The name of the scalar type, for messages.
fn scalar_name<A: Field>() -> &'static str {
    if crate::scalar::eps::<A>() < 1e-10 {
        "c64"
    } else {
        "c32"
    }
}

impl<A: Field> PeriodicCell<A> {
    /// The same cell in double precision: `K` and `M` in double precision where the cell keeps
    /// them ([`PeriodicCell::with_double_data`]: a [`Track`](crate::track::Track)'s cell),
    /// else as the scalar type holds them (promoted exactly); `e^{iν}` formed in double
    /// precision.
    fn in_double(&self) -> PeriodicCell<c64> {
        let (kp, mp) = match &self.double {
            Some(km) => (
                km.0.mapv(|x| c64::new(x, 0.0)),
                km.1.mapv(|x| c64::new(x, 0.0)),
            ),
            None => (promote(&self.kp), promote(&self.mp)),
        };
        let eiv = c64::new(self.nu.cos(), self.nu.sin());
        PeriodicCell {
            n: self.n,
            ni: self.ni,
            dofs: self.dofs,
            perm: self.perm.clone(),
            inv_perm: self.inv_perm.clone(),
            ek: kp.mapv(|k| eiv * k),
            mp,
            kp,
            nu: self.nu,
            damping: self.damping,
            exact: self.exact.clone(),
            double: None,
        }
    }
}

/// A semi-infinite stiffness refined by Newton's method, and how the refinement went.
#[derive(Debug, Clone)]
pub(super) struct Refined {
    /// The refined `P`.
    pub(super) p: Array2<c64>,
    /// The last correction relative to `‖P‖`.
    pub(super) last: f64,
}

/// Newton's method on `P = K_self + K_cross T`, `T = −(K_other + P)⁻¹ K_back`, from `p0`, at
/// most `steps` steps, stopping once a correction is at most [`REFINED_TOLERANCE`] of `‖P‖`.
/// For `P_a` the arguments are `(K_aa, K_ab, K_ba, K_bb)`; for `P_b` `(K_bb, K_ba, K_ab, K_aa)`.
pub(super) fn refine(
    k: [&Array2<c64>; 4],
    p0: &Array2<c64>,
    steps: usize,
    omega: f64,
) -> Result<Refined> {
    let [k_self, k_cross, k_back, k_other] = k;
    let n = p0.nrows();
    let mut p = p0.clone();
    let mut last = f64::INFINITY;
    for _ in 0..steps {
        let z = inv(&(k_other + &p), "K + P (Newton refinement)", omega)?;
        let t = -z.dot(k_back);
        let f = k_self + &k_cross.dot(&t) - &p;
        let w = k_cross.dot(&z);
        // (I + Tᵀ ⊗ W) vec δ = vec F, vec by columns: (W δ T)_{rc} = Σ_{ij} W_{ri} δ_{ij} T_{jc}
        let m = Array2::from_shape_fn((n * n, n * n), |(row, col)| {
            let (r, c) = (row % n, row / n);
            let (i, j) = (col % n, col / n);
            let id = if row == col {
                c64::new(1.0, 0.0)
            } else {
                c64::new(0.0, 0.0)
            };
            id + w[[r, i]] * t[[j, c]]
        });
        let rhs = ndarray::Array1::from_shape_fn(n * n, |row| f[[row % n, row / n]]);
        let d = inv(&m, "Stein operator of Newton's step", omega)?.dot(&rhs);
        let delta = Array2::from_shape_fn((n, n), |(r, c)| d[c * n + r]);
        p += &delta;
        last = fro(delta.view()) / fro(p.view()).max(f64::MIN_POSITIVE);
        if last <= REFINED_TOLERANCE {
            break;
        }
    }
    Ok(Refined { p, last })
}

/// The check of the [module](self) documentation on a refined stiffness.
fn check_refined<A: Field>(r: &Refined, what: &'static str, omega: f64) -> Result<()> {
    if r.last <= REFINED_TOLERANCE {
        return Ok(());
    }
    Err(Error::Precision {
        scalar: scalar_name::<A>(),
        omega,
        what,
        measured: r.last,
        bound: REFINED_TOLERANCE,
    })
}

/// The spectral radius of a propagator must be at most `1 + GROWTH`.
fn check_decaying<A: Field>(t: &Array2<c64>, what: &'static str, omega: f64) -> Result<()> {
    let (lam, _) = t.eig()?;
    let rho = lam.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if rho <= 1.0 + GROWTH {
        return Ok(());
    }
    Err(Error::Precision {
        scalar: scalar_name::<A>(),
        omega,
        what,
        measured: rho,
        bound: 1.0 + GROWTH,
    })
}

/// The chain at `omega` by the route of the [module](self) documentation.
pub(super) fn solve<A: Field>(cell: &PeriodicCell<A>, omega: f64) -> Result<InfiniteChain<A>> {
    let cond64 = cell.in_double().condense_unchecked(omega)?;
    let cond = demote_condensed(&cond64);
    let waves = Waves::from_condensed(cond.clone())?;
    let chain = refined_chain::<A>(cond64, &waves, MAX_NEWTON_STEPS)?;
    Ok(rounded(cell, omega, Some(waves), cond, &chain))
}

/// [`PeriodicCell::solve_by_reduction`] in single precision: the cell condensed and reduced in
/// double precision (from the double-precision data where the cell keeps them), the chain
/// formed in double precision and rounded to the scalar type.
pub(super) fn solve_by_reduction<A: Field>(
    cell: &PeriodicCell<A>,
    omega: f64,
) -> Result<InfiniteChain<A>> {
    let cond64 = cell.in_double().condense_unchecked(omega)?;
    let (pa, pb) = super::reduction::semi_infinite(&cond64, cell.nu == 0.0)?;
    let cond = demote_condensed(&cond64);
    let chain = InfiniteChain::from_stiffnesses(cond64, &pa, &pb, None)?;
    Ok(rounded(cell, omega, None, cond, &chain))
}

/// The condensed cell rounded to the scalar type.
fn demote_condensed<A: Field>(cond64: &Condensed<c64>) -> Condensed<A> {
    Condensed {
        omega: cond64.omega,
        n: cond64.n,
        kff: demote(&cond64.kff),
        dfi: demote(&cond64.dfi),
        dii_inv: demote(&cond64.dii_inv),
    }
}

/// The double-precision `chain` rounded to the scalar type, beside the rounded condensed
/// cell `cond` and the waves (if any), with the cell's exact span.
fn rounded<A: Field>(
    cell: &PeriodicCell<A>,
    omega: f64,
    waves: Option<Waves<A>>,
    cond: Condensed<A>,
    chain: &InfiniteChain<c64>,
) -> InfiniteChain<A> {
    InfiniteChain {
        waves,
        cond,
        z_inv: demote(&chain.z_inv),
        ta: demote(&chain.ta),
        tb: demote(&chain.tb),
        exact: None,
    }
    .with_exact(cell.exact.clone().map(|e| (e, cell.eta(omega))))
}

/// The double-precision chain from the double-precision condensed cell and the semi-infinite
/// stiffnesses of `waves` refined by at most `steps` Newton steps, checked.
pub(super) fn refined_chain<A: Field>(
    cond64: Condensed<c64>,
    waves: &Waves<A>,
    steps: usize,
) -> Result<InfiniteChain<c64>> {
    refined_chain_from::<A>(cond64, &promote(&waves.pa), &promote(&waves.pb), steps)
}

/// [`refined_chain`] from given starting stiffnesses.
pub(super) fn refined_chain_from<A: Field>(
    cond64: Condensed<c64>,
    pa0: &Array2<c64>,
    pb0: &Array2<c64>,
    steps: usize,
) -> Result<InfiniteChain<c64>> {
    let omega = cond64.omega;
    let (kaa, kab, kba, kbb) = (cond64.kaa(), cond64.kab(), cond64.kba(), cond64.kbb());
    let pa = refine([&kaa, &kab, &kba, &kbb], pa0, steps, omega)?;
    check_refined::<A>(
        &pa,
        "last Newton correction of P_a (relative), refining the single-precision wave split in double precision",
        omega,
    )?;
    let pb = refine([&kbb, &kba, &kab, &kaa], pb0, steps, omega)?;
    check_refined::<A>(
        &pb,
        "last Newton correction of P_b (relative), refining the single-precision wave split in double precision",
        omega,
    )?;
    let chain = InfiniteChain::from_stiffnesses(cond64, &pa.p, &pb.p, None)?;
    check_decaying::<A>(
        &chain.ta,
        "spectral radius of T_a after refinement (a growing wave taken for a decaying one)",
        omega,
    )?;
    check_decaying::<A>(
        &chain.tb,
        "spectral radius of T_b after refinement (a growing wave taken for a decaying one)",
        omega,
    )?;
    Ok(chain)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{Track, TrackParams};

    /// The paper's track at 80 Hz: its c64 cell and waves.
    fn paper() -> (Condensed<c64>, Waves<c64>) {
        let t = Track::<c64>::new(&TrackParams::default()).unwrap();
        let w = 2.0 * std::f64::consts::PI * 80.0;
        let cond = t.cell().condense(w).unwrap();
        (cond.clone(), Waves::from_condensed(cond).unwrap())
    }

    /// A start perturbed by 1e-2 and one step allowed: the step's correction (~1e-2 of ‖P‖)
    /// is the error measured, beyond the bound, and the chain is refused naming it; with
    /// [`MAX_NEWTON_STEPS`] the same start converges and the refined P is c64's to 1e-10
    /// (c64's own P from S is accurate to a backward error below 4e-13, `RICCATI_TOLERANCE`; 1e-10
    /// leaves room for the Riccati equation's conditioning at 80 Hz, |μ| ≈ 0.6–0.9).
    #[test]
    fn a_perturbed_split_is_refused_or_refined() {
        let (cond, waves) = paper();
        let pa0 = waves.pa.mapv(|z| z * c64::new(1.01, 0.004));
        let err = refined_chain_from::<crate::c32>(cond.clone(), &pa0, &waves.pb, 1).unwrap_err();
        match err {
            Error::Precision {
                scalar,
                measured,
                bound,
                ..
            } => {
                assert_eq!(scalar, "c32");
                assert!(measured > 1e-3 && measured < 3e-2, "{measured}");
                assert_eq!(
                    bound.to_bits(),
                    REFINED_TOLERANCE.to_bits(),
                    "the bound named"
                );
            }
            e => panic!("{e}"),
        }
        let ch = refined_chain_from::<crate::c32>(cond, &pa0, &waves.pb, MAX_NEWTON_STEPS).unwrap();
        let pa = &ch.cond.kaa() + &ch.cond.kab().dot(&ch.ta);
        let e = fro((&pa - &waves.pa).view()) / fro(waves.pa.view());
        assert!(e < 1e-10, "{e}");
    }

    /// The other solution of the same equation, `P = N_b X_b⁻¹` from the growing waves, solves
    /// it exactly (Newton stops at once) but its `T_a` grows: refused by the spectral radius,
    /// the measured radius beyond 1.
    #[test]
    fn the_growing_solution_is_refused() {
        let (cond, waves) = paper();
        let xb_inv = inv(&waves.xb, "X_b", 0.0).unwrap();
        let growing = waves.nb.dot(&xb_inv);
        let r = refine(
            [&cond.kaa(), &cond.kab(), &cond.kba(), &cond.kbb()],
            &growing,
            MAX_NEWTON_STEPS,
            cond.omega,
        )
        .unwrap();
        let moved = fro((&r.p - &growing).view()) / fro(growing.view());
        assert!(
            moved < 1e-6,
            "it solves the equation already: moved by {moved:e}"
        );
        match refined_chain_from::<crate::c32>(cond, &growing, &waves.pb, MAX_NEWTON_STEPS) {
            Err(Error::Precision { measured, what, .. }) => {
                assert!(what.contains("T_a"), "{what}");
                assert!(measured > 1.0 + 1e-3, "{measured}");
            }
            r => panic!("not refused: {:?}", r.map(|_| ())),
        }
    }
}
