//! Symplecticity, pairing, reciprocity, the infinite track against a long finite chain, and
//! mesh refinement.

use crate::for_both;
use crate::strategies::*;
use proptest::prelude::*;
use railvib::periodic::FiniteChain;
use railvib::scalar::{re, to_f64};
use railvib::track::{Track, TrackParams};
use railvib::Field;
use std::f64::consts::PI;

// Tolerances of this file, (c64, c32), each with its reason.
/// ‖S'ᵀJS' − J‖/‖S'‖² of the scaled S: entries up to ~1e2 at 3 kHz, a few ulps of ‖K‖.
const SYMPLECTIC: Tol = Tol {
    c64: 1e-12,
    c32: 1e-4,
};
/// |λλ' − 1|: eigenvalue errors of an S whose near-double eigenvalues at band edges lose half
/// the digits (plus the conditioning model in `pairing`).
const PAIRING: Tol = Tol {
    c64: 1e-7,
    c32: 3e-2,
};
/// G(a, b) against G(b, a): propagated by T_a one way and T_b the other.
const RECIPROCITY: Tol = Tol {
    c64: 1e-8,
    c32: 2e-2,
};
/// The decay the finite chain must give the slowest wave before its ends.
const CHAIN_DECAY: Tol = Tol {
    c64: 1e-10,
    c32: 1e-5,
};
/// Infinite against finite chain: that truncation and the banded LU; measured 1.3e-10 in c64.
const FINITE_CHAIN: Tol = Tol {
    c64: 1e-9,
    c32: 5e-3,
};

/// Whether a typed refusal of the LAPACK path in single precision is justified: the c32 transfer
/// matrix's eigenvalues are farther from the c64 ones (each matched to the nearest) than the
/// `10 √ε` by which the wave split may let a right-going |μ| exceed 1. Near an undamped
/// clamped-span resonance the c32 condensation cancels and S's eigenvalues move by 5–10 %
/// (1.44 kHz, Timoshenko, 0.77 m spans: the propagating pair at |μ| = 1.047); there a refusal
/// by name is the right answer, and anywhere else one would be a bug.
fn c32_refusal_justified<A: Field>(p: &TrackParams, f: f64) -> bool {
    use ndarray_linalg::Eig;
    if railvib::scalar::eps::<A>() < 1e-10 {
        return false;
    }
    let w = 2.0 * PI * f;
    let eig64 = |t: Track<railvib::c64>| t.cell().transfer_matrix(w).ok()?.eig().ok();
    let eig = |t: Track<A>| {
        let s = t.cell().transfer_matrix(re::<A>(w)).ok()?;
        s.eig()
            .ok()
            .map(|(l, _)| l.iter().map(|z| c64_of(*z)).collect::<Vec<_>>())
    };
    // where c64 cannot form S either, the refusal is c64's too; where only c32 cannot, it is not
    // justified by this rule
    let Some((l64, _)) = Track::<railvib::c64>::new(p).ok().and_then(eig64) else {
        return true;
    };
    let Some(l) = Track::<A>::new(p).ok().and_then(eig) else {
        return false;
    };
    let worst = l
        .iter()
        .map(|z| {
            l64.iter()
                .map(|y| (z - y).norm() / y.norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    worst > 10.0 * railvib::scalar::eps::<A>().sqrt()
}

/// A result of the LAPACK path at `f` Hz, or a rejection of the case where c32 refuses justly
/// ([`c32_refusal_justified`], or single precision's own check, `Error::Precision`); any other
/// error fails the property.
pub(crate) fn or_justified_refusal<A: Field, T>(
    r: railvib::Result<T>,
    p: &TrackParams,
    f: f64,
) -> Result<T, TestCaseError> {
    match r {
        Ok(x) => Ok(x),
        Err(railvib::Error::Singular { .. }) if c32_refusal_justified::<A>(p, f) => Err(
            TestCaseError::reject("c32 refused where its S's eigenvalues moved beyond 10 √ε"),
        ),
        // the a-posteriori check of single precision's route (railvib::periodic::single): a
        // refusal by name, naming c32, where the answer could be beyond c32's tolerance
        Err(railvib::Error::Precision { scalar: "c32", .. })
            if railvib::scalar::eps::<A>() > 1e-10 =>
        {
            Err(TestCaseError::reject(
                "c32 refused by its check (periodic::single)",
            ))
        }
        Err(e) => Err(TestCaseError::fail(format!("{f} Hz: {e}"))),
    }
}

/// The waves at `f` Hz, or a rejection where c32 refuses justly.
fn waves_or_justified_refusal<A: Field>(
    p: &TrackParams,
    f: f64,
) -> Result<railvib::periodic::Waves<A>, TestCaseError> {
    let t = Track::<A>::new(p).unwrap();
    or_justified_refusal::<A, _>(t.cell().waves(re::<A>(2.0 * PI * f)), p, f)
}

/// ‖S'ᵀJS' − J‖/‖S'‖² of the scaled transfer matrix.
/// c64: S' has entries up to ~1e2 at 3 kHz, and forming it costs a few ulps of ‖K‖: 1e-12.
/// c32: the same in f32 arithmetic: 1e-4.
fn symplectic<A: Field>(
    p: TrackParams,
    ne: usize,
    exact: bool,
    f: f64,
) -> Result<(), TestCaseError> {
    let p = with_element(p, ne, exact);
    let w = waves_or_justified_refusal::<A>(&p, f)?;
    let r = w.symplectic_residual();
    prop_assert!(
        r < SYMPLECTIC.of::<A>(),
        "residual {r} at f = {f} Hz, {p:?}"
    );
    Ok(())
}
for_both!(256, symplectic, (p in track_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), f in freq_hz(0.1, 3000.0)));

/// μ ↔ 1/μ pairing measured on the eigenvalues of S(ω) alone (eq. 12; computed here by LAPACK
/// from `transfer_matrix()`, not from the library's split): they can be matched into pairs with
/// λ λ' = 1, and the n right-going constants the library returns are exactly the members with
/// |λ| < 1 (for ν > 0), |λ| ≤ 1 on the unit circle (ν = 0).
/// The pairing error |λ λ' − 1| is an eigenvalue error: of an S with ‖S'‖ up to ~1e2 whose
/// near-double eigenvalues at band edges lose half the digits (1e-7 in c64, 3e-2 in c32), and of
/// the smallest eigenvalue, whose relative error grows as ε κ(S) ≈ ε/|λ_min|² (λ_min from the
/// eigenvalues computed here). Where that model exceeds 0.1 — only in c32, above ~2 kHz on soft
/// tracks, |λ_min| < 1e-3 — single precision cannot resolve the pair and the case is skipped.
fn pairing<A: Field>(p: TrackParams, ne: usize, exact: bool, f: f64) -> Result<(), TestCaseError> {
    use ndarray_linalg::Eig;
    let p = with_element(p, ne, exact);
    let w = waves_or_justified_refusal::<A>(&p, f)?;
    let tl = PAIRING.of::<A>();
    // eigenvalues of the scaled S' (similar to S, same eigenvalues, entries of order one)
    let (lam, _) = w.scaled_transfer_matrix().eig().unwrap();
    let mut pool: Vec<railvib::c64> = lam.iter().map(|z| c64_of(*z)).collect();
    let lam_min = pool.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
    let tl = tl.max(10.0 * railvib::scalar::eps::<A>() / (lam_min * lam_min));
    prop_assume!(
        tl < 0.1,
        "not resolvable in this precision: |lambda_min| = {:e}",
        lam_min
    );
    let n = pool.len() / 2;
    prop_assert_eq!(n, 2);
    let mut inside = Vec::new();
    while let Some(a) = pool.pop() {
        let (k, err) = pool
            .iter()
            .enumerate()
            .map(|(k, b)| (k, (a * b - 1.0).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        prop_assert!(
            err < tl,
            "no partner for {a}: best |mu mu' - 1| = {err:e} at f = {f}"
        );
        let b = pool.swap_remove(k);
        inside.push(if a.norm() < b.norm() { a } else { b });
    }
    for m in w.mu().iter().map(|z| c64_of(*z)) {
        prop_assert!(m.norm() <= 1.0 + tl, "|mu| = {} at f = {f}", m.norm());
        if p.loss_angle > 0.0 {
            prop_assert!(
                m.norm() < 1.0,
                "|mu| = {} with nu = {}",
                m.norm(),
                p.loss_angle
            );
            let d = inside
                .iter()
                .map(|z| (z - m).norm())
                .fold(f64::INFINITY, f64::min);
            prop_assert!(
                d < tl * m.norm().max(1e-3),
                "mu {m} is not an inside eigenvalue of S: {inside:?}"
            );
        }
    }
    Ok(())
}
for_both!(256, pairing, (p in track_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), f in freq_hz(0.1, 3000.0)));

/// Reciprocity G(x, x') = G(x', x) of the infinite track for random pairs of points up to
/// ~5 cells apart. Propagating across cells uses T_a one way and T_b the other, so the two sides
/// are computed by different products: 1e-8 (c64), 2e-2 (c32) relative.
fn reciprocity<A: Field>(
    p: TrackParams,
    ne: usize,
    exact: bool,
    f: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    // ν = 0 is covered too; an exact pass-band edge is a measure-zero event.
    let p = with_element(p, ne, exact);
    let t = Track::<A>::new(&p).unwrap();
    let ch = or_justified_refusal::<A, _>(t.solve(2.0 * PI * f), &p, f)?;
    let l = p.sleeper_spacing;
    let a = ch.prepare(&t.rail_point(x1 * l));
    let b = ch.prepare(&t.rail_point(x2 * l));
    let gab = c64_of(ch.receptance(&a, &b));
    let gba = c64_of(ch.receptance(&b, &a));
    let scale = c64_of(ch.receptance(&a, &a))
        .norm()
        .max(c64_of(ch.receptance(&b, &b)).norm());
    prop_assert!(
        (gab - gba).norm() < RECIPROCITY.of::<A>() * scale,
        "G(a,b) = {gab}, G(b,a) = {gba} at f = {f} Hz"
    );
    Ok(())
}
for_both!(256, reciprocity, (p in track_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), f in freq_hz(0.1, 3000.0), x1 in -5.0..5.0f64, x2 in -5.0..5.0f64));

/// The periodic (infinite) solution against a long finite chain of the same cells with clamped
/// ends, for 1–3 elements per span. The chain is made long enough that the slowest wave decays by
/// 1e-10 (c64) / 1e-5 (c32) before reaching an end and back; what remains is that truncation and
/// rounding in a banded LU of a few thousand unknowns: measured worst 1.3e-10 (957 Hz, ν = 0.05,
/// 724 cells each side), asserted 1e-9 (c64); 5e-3 (c32) relative to the point receptance.
fn against_finite_chain<A: Field>(
    p0: TrackParams,
    ne: usize,
    nu: f64,
    f: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    let p = TrackParams {
        elements_per_span: ne,
        ..p0.with_loss_angle(nu)
    };
    let t = Track::<A>::new(&p).unwrap();
    let omega = 2.0 * PI * f;
    let ch = t.solve(omega).unwrap();
    let mu_max = ch
        .waves()
        .unwrap()
        .mu()
        .iter()
        .map(|z| to_f64::<A>(z.abs()))
        .fold(0.0, f64::max);
    let decay = CHAIN_DECAY.of::<A>();
    let half = ((decay.ln() / mu_max.ln()) / 2.0).ceil().max(10.0) as i64 + 6;
    prop_assume!(half < 4000);
    let fin = FiniteChain::new(t.cell().clone(), -half, (2 * half) as usize).unwrap();
    let fs = fin.solve(re::<A>(omega)).unwrap();
    let l = p.sleeper_spacing;
    let (pa, pb) = (t.rail_point(x1 * l), t.rail_point(x2 * l));
    let gi = c64_of(ch.receptance(&ch.prepare(&pa), &ch.prepare(&pb)));
    let gf = c64_of(fs.receptance(&pa, &pb).unwrap());
    let scale = c64_of(ch.receptance(&ch.prepare(&pa), &ch.prepare(&pa))).norm();
    prop_assert!(
        (gi - gf).norm() < FINITE_CHAIN.of::<A>() * scale,
        "infinite {gi} vs finite {gf} at f = {f} Hz, nu = {nu}, {half} cells each side"
    );
    Ok(())
}
for_both!(64, against_finite_chain, (p in track_params(), ne in 1usize..4, nu in 0.05..0.5f64, f in freq_hz(0.1, 3000.0), x1 in -3.0..3.0f64, x2 in -3.0..3.0f64));

/// Refinement: the mid-span point receptance near 1500 Hz with n = 1, 2, 4, 8 elements per span
/// converges to the n = 32 value with the rate of cubic Hermite elements, error ∝ h⁴ (the
/// eigenvalue error of the consistent-mass element); asserted as an observed rate ≥ 3.5.
#[test]
fn refinement_converges_at_fourth_order() {
    let g = |n: usize| {
        let p = TrackParams {
            elements_per_span: n,
            ..TrackParams::default()
        };
        let t = Track::<railvib::c64>::new(&p).unwrap();
        t.point_receptance(0.5 * p.sleeper_spacing, 2.0 * PI * 1500.0)
            .unwrap()
    };
    let reference = g(32);
    let errs: Vec<f64> = [1, 2, 4, 8]
        .iter()
        .map(|&n| (g(n) - reference).norm() / reference.norm())
        .collect();
    let hs: Vec<f64> = [1.0, 2.0, 4.0, 8.0]
        .iter()
        .map(|n: &f64| (1.0 / n).ln())
        .collect();
    let ls: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let (mh, ml) = (hs.iter().sum::<f64>() / 4.0, ls.iter().sum::<f64>() / 4.0);
    let slope = hs
        .iter()
        .zip(&ls)
        .map(|(h, l)| (h - mh) * (l - ml))
        .sum::<f64>()
        / hs.iter().map(|h| (h - mh).powi(2)).sum::<f64>();
    assert!(slope >= 3.5, "observed rate {slope}, errors {errs:?}");
    assert!(
        errs.windows(2).all(|w| w[1] < w[0]),
        "not monotone: {errs:?}"
    );
}
