//! The infinite chain in single precision: every step from the data in double precision, an
//! a-posteriori check of the semi-infinite stiffnesses, the answers rounded, and a refusal
//! where the check fails.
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
//! For a scalar type whose `ε` is above 1e-10 (`c32`), every step from the cell's data to an
//! answer is taken in double precision and the answer rounded to the scalar type:
//!
//! 1. the cell's `D(ω)` is condensed in double precision, from the double-precision `K` and `M`
//!    where the cell keeps them (a [`Track`](crate::track::Track)'s and a pattern's cell:
//!    `PeriodicCell::with_double_data`, crate-internal), else from the scalar type's, promoted
//!    exactly ([`PeriodicCell::condense`] returns it rounded);
//! 2. `S` and its wave split in double precision ([`PeriodicCell::transfer_matrix`] and
//!    [`PeriodicCell::waves`] return them rounded; [`Condensed::transfer_matrix`] and
//!    [`Waves::from_condensed`] given single-precision blocks promote them exactly and do the
//!    same);
//! 3. the split's semi-infinite stiffnesses `P_a`, `P_b` are checked, a posteriori, by Newton's
//!    method on the chain's own equation `P_a = K_aa − K_ab (K_bb + P_a)⁻¹ K_ba` (and its
//!    mirror image for `P_b`), in double precision: each step solves the Stein equation
//!    `δ + W δ T = F(P)`, `W = K_ab (K_bb + P)⁻¹`, `T = −(K_bb + P)⁻¹ K_ba`,
//!    `F(P) = K_aa + K_ab T − P`, as one `n² × n²` system (from the double-precision split the
//!    first step normally ends it);
//! 4. the loaded cell `(K_ff + diag(P_b, P_a))⁻¹` and the propagators `T_a`, `T_b` are formed
//!    in double precision and rounded to the scalar type, as are the condensed blocks the
//!    receptances read.
//!
//! The chain is returned only if the check of step 3 passes: Newton's last correction is at
//! most [`REFINED_TOLERANCE`] of `‖P‖` within [`MAX_NEWTON_STEPS`] steps, and the solution is
//! the decaying one, the spectral radius of `T_a` and of `T_b` at most `1 + `[`GROWTH`] (the
//! equation has a solution for every choice of `n` of the `2n` waves: a split that took a
//! growing wave for a decaying one solves it too). Otherwise the chain is refused with
//! [`Error::Precision`], naming the scalar type, the frequency, the measured correction or
//! radius and its bound. What is left of single precision in an answer is the rounding of
//! accurate matrices to `f32`, the receptances' few products in `f32`, and the frequency
//! itself, an `f32` (`ω` rounded by up to 6e-8 of itself: near a sharp resonance the answer is
//! that of the rounded frequency).
//!
//! # Measured
//! A grid of the ±90 % envelope of Table 2 (spacing, EI, the three support stiffnesses
//! together and the rail mass each ×0.1, 0.55, 1, 1.45, 1.9; 1, 2 or 4 elements or the exact
//! span; Euler–Bernoulli and Timoshenko; ν 0.05 and 0.2; 16 frequencies log-spaced over
//! 1–3000 Hz: 160 000 cases), `c32` against `c64`:
//!
//! | quantity | before (every step in `c32`, or the split in `c32` refined) | now |
//! |---|---|---|
//! | `waves`' `P_a`, `P_b` (Frobenius, relative) | beyond 5e-3 in 11 505 of 80 000, up to 17 | none beyond, at most 1.4e-6 |
//! | the chain's receptances (relative to the larger driving point) | all-`c32`: 3577 of 46 080 beyond 5e-3, up to 3.0; split in `c32` refined: 2 of 46 080 refused, the worst accepted 2.0e-5 | none refused, at most 3.5e-5 |
//! | the coupled model's `transfer_26` (Euler–Bernoulli, 80 000 cases; each row relative to its norm) | beyond 5e-3 in 3312 of 80 000, up to 1.2 | none beyond, at most 6.0e-8 |
//!
//! (The "before" figures are earlier measurements over the same envelope, on grids of other
//! points.) Before, with the eigenvalue problem kept in
//! single precision and only `P_a`, `P_b` refined, the waves a caller read
//! ([`PeriodicCell::waves`], [`InfiniteChain::waves`]) and what was formed from them (the
//! coupled model's `transfer_26`) were the unrefined ones: wrong without a word.
//!
//! # The other single-precision paths
//! - [`PeriodicCell::solve_by_reduction`] in `c32` condenses the cell in double precision from
//!   the double-precision data, runs the cyclic reduction in double precision (with its own
//!   checks) and rounds the chain. Before, wholly in `c32`, a pattern's receptance (three equal
//!   spans, the same envelope, 1–4 elements, 16 frequencies over 1–3000 Hz, ν 0.05 and 0.2:
//!   80 000 cases) was beyond 5e-3 of `c64` in 12 211 cases, up to 14.1; after, at most 5.7e-5.
//! - The two-dof kernel of the coupled model works in double precision and reads the
//!   double-precision data (its module documentation gives the numbers).
//! - The coupled model's `transfer_26` in `c32` is that of a `c64` model of the same vehicle,
//!   track and wheel positions, rounded.
//! - Low-level calls on blocks the caller forms in `c32` ([`Condensed`] from elsewhere, a cell
//!   built from `c32` matrices) get the exact answer for those rounded data: rounding `K` and
//!   `M` to `f32` alone was measured to cost up to 1.5 on short spans (above).
//!
//! `c64` keeps the route of [`InfiniteChain`] (its property over the ±90 % envelope against a
//! finite chain holds), at no cost from this module.
//!
//! # Cost
//! One condensation and one wave split in double precision (as `c64`), one or two Newton
//! steps (each an `n × n` and an `n² × n²` inversion, `n` = 2 for a track) and two `n × n`
//! eigenvalue problems for the check, and the rounding. `benches/core.rs`, group
//! `c32_track_solve`, gives the figures (the paper's track at 80 Hz). Single precision saves
//! no time here; it is kept correct, for callers who store or pass on `c32`.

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
pub(super) fn demote<A: Field>(x: &Array2<c64>) -> Array2<A> {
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

/// The cell condensed at `omega` in double precision (step 1 of the [module](self)
/// documentation).
pub(super) fn condensed_in_double<A: Field>(
    cell: &PeriodicCell<A>,
    omega: f64,
) -> Result<Condensed<c64>> {
    cell.in_double().condense_unchecked(omega)
}

/// [`PeriodicCell::condense`] in single precision: condensed in double precision, rounded.
pub(super) fn condensed<A: Field>(cell: &PeriodicCell<A>, omega: f64) -> Result<Condensed<A>> {
    Ok(demote_condensed(&condensed_in_double(cell, omega)?))
}

/// The wave split of a double-precision condensed cell, in double precision, rounded to the
/// scalar type (the condensed cell it carries included).
pub(super) fn waves_in_double<A: Field>(cond64: Condensed<c64>) -> Result<Waves<A>> {
    Ok(demote_waves(&Waves::<c64>::from_condensed(cond64)?))
}

/// Exact promotion of a condensed cell to `c64`.
pub(super) fn promote_condensed<A: Field>(cond: &Condensed<A>) -> Condensed<c64> {
    map_condensed(cond, promote)
}

/// A double-precision wave split rounded to the scalar type.
fn demote_waves<A: Field>(w: &Waves<c64>) -> Waves<A> {
    let v = |x: &ndarray::Array1<c64>| x.mapv(|z| A::complex(re::<A>(z.re), re::<A>(z.im)));
    Waves {
        cond: demote_condensed(&w.cond),
        s: demote(&w.s),
        s_scaled: demote(&w.s_scaled),
        kappa: w.kappa,
        mu: v(&w.mu),
        mu_left: v(&w.mu_left),
        xa: demote(&w.xa),
        na: demote(&w.na),
        xb: demote(&w.xb),
        nb: demote(&w.nb),
        pa: demote(&w.pa),
        pb: demote(&w.pb),
    }
}

/// The chain at `omega` by the route of the [module](self) documentation.
pub(super) fn solve<A: Field>(cell: &PeriodicCell<A>, omega: f64) -> Result<InfiniteChain<A>> {
    let cond64 = condensed_in_double(cell, omega)?;
    let waves64 = Waves::<c64>::from_condensed(cond64.clone())?;
    let chain = refined_chain_from::<A>(cond64, &waves64.pa, &waves64.pb, MAX_NEWTON_STEPS)?;
    let waves = demote_waves(&waves64);
    let cond = waves.cond.clone();
    Ok(rounded(cell, omega, Some(waves), cond, &chain))
}

/// [`PeriodicCell::solve_by_reduction`] in single precision: the cell condensed and reduced in
/// double precision (from the double-precision data where the cell keeps them), the chain
/// formed in double precision and rounded to the scalar type.
pub(super) fn solve_by_reduction<A: Field>(
    cell: &PeriodicCell<A>,
    omega: f64,
) -> Result<InfiniteChain<A>> {
    let cond64 = condensed_in_double(cell, omega)?;
    let (pa, pb) = super::reduction::semi_infinite(&cond64, cell.nu == 0.0)?;
    let cond = demote_condensed(&cond64);
    let chain = InfiniteChain::from_stiffnesses(cond64, &pa, &pb, None)?;
    Ok(rounded(cell, omega, None, cond, &chain))
}

/// The condensed cell rounded to the scalar type.
fn demote_condensed<A: Field>(cond64: &Condensed<c64>) -> Condensed<A> {
    map_condensed(cond64, demote)
}

/// A condensed cell with `f` applied to each of its matrices.
fn map_condensed<A: Field, B: Field>(
    cond: &Condensed<A>,
    f: impl Fn(&Array2<A>) -> Array2<B>,
) -> Condensed<B> {
    Condensed {
        omega: cond.omega,
        n: cond.n,
        kff: f(&cond.kff),
        dfi: f(&cond.dfi),
        dii_inv: f(&cond.dii_inv),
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
/// stiffnesses `pa0`, `pb0` refined by at most `steps` Newton steps, checked.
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
        "last Newton correction of P_a (relative), checking the double-precision wave split by Newton's method",
        omega,
    )?;
    let pb = refine([&kbb, &kba, &kab, &kaa], pb0, steps, omega)?;
    check_refined::<A>(
        &pb,
        "last Newton correction of P_b (relative), checking the double-precision wave split by Newton's method",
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
