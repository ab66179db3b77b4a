//! The semi-infinite chain stiffnesses `P_a`, `P_b` without the transfer matrix: cyclic
//! reduction on the condensed blocks.
//!
//! The interfaces of the unloaded chain obey `K_ba u_{k−1} + (K_aa + K_bb) u_k + K_ab u_{k+1} =
//! 0`. The decaying solution `u_{k+1} = T_a u_k` makes `T_a` the minimal solvent of
//! `K_ba + (K_aa + K_bb) T + K_ab T² = 0`, and eliminating every other interface, again and
//! again (cyclic reduction: Bini, Latouche & Meini, *Numerical Methods for Structured Markov
//! Chains*, 2005, §7.3),
//! ```text
//!   S = A₀⁻¹,  Â ← Â − A₁ S A₋₁,  A₀ ← A₀ − A₋₁ S A₁ − A₁ S A₋₁,
//!   A₋₁ ← −A₋₁ S A₋₁,  A₁ ← −A₁ S A₁,
//! ```
//! from `A₋₁ = K_ba`, `A₀ = Â = K_aa + K_bb`, `A₁ = K_ab`, the couplings shrink as
//! `|μ|^{2^k}` (quadratic convergence) and `T_a = −Â⁻¹ K_ba`, `P_a = K_aa + K_ab T_a`; the
//! mirror image gives `T_b` and `P_b = K_bb + K_ba T_b`. Only the blocks of the cell enter — no
//! `K_ab⁻¹` — so nothing grows like `|μ_min|⁻²`, and a cell of many spans (whose `S` cannot
//! even be formed in double precision) is as easy as one. It needs the waves off the unit
//! circle: with ν = 0 and a propagating wave it does not converge, and says so — also when
//! the couplings shrink only because `A₀` grows: a result is accepted only if it solves the
//! quadratic to [`super::RICCATI_TOLERANCE`] (backward error) and, for an undamped cell,
//! every eigenvalue of `T` lies inside the unit circle by more than 1e-6. An undamped cell with
//! an exact span is not reduced at all ([`super::PeriodicCell::solve_by_reduction`] refuses
//! it): on such cells a wave within 1e-11 of the circle was taken the wrong way with both
//! checks passed.

use super::Condensed;
use crate::error::{Error, Result};
use crate::linalg::{fro, inv};
use crate::scalar::Field;
use ndarray::{s, Array2};

/// How far inside the unit circle every wave of an undamped cell's result must be: within
/// 1e-6 it is a propagating wave (|μ| = 1 exactly), which the reduction cannot orient and
/// leaves up to ~5e-8 inside.
const UNIT_CIRCLE: f64 = 1e-6;

/// The most reduction steps (a decay of `|μ|^{2^60}`).
const MAX_STEPS: usize = 60;

/// `(T, Â)` of the minimal solvent of `am + a0 T + ap T² = 0`.
fn solvent<A: Field>(
    am: &Array2<A>,
    a0: &Array2<A>,
    ap: &Array2<A>,
    omega: f64,
    undamped: bool,
) -> Result<Array2<A>> {
    let (mut m, mut z, mut p, mut hat) = (am.clone(), a0.clone(), ap.clone(), a0.clone());
    let scale = fro(a0.view()).max(fro(am.view())).max(f64::MIN_POSITIVE);
    for _ in 0..MAX_STEPS {
        let s = inv(&z, "cyclic reduction A0", omega)?;
        let sm = s.dot(&m);
        let sp = s.dot(&p);
        hat = &hat - &p.dot(&sm);
        z = &z - &m.dot(&sp) - &p.dot(&sm);
        m = -m.dot(&sm);
        p = -p.dot(&sp);
        let left = fro(m.view()).min(fro(p.view()));
        if !(left.is_finite()) {
            break;
        }
        if left <= 1e-18 * scale {
            let t = -inv(&hat, "cyclic reduction Â", omega)?.dot(am);
            // the couplings can also shrink while A₀ grows without bound (a wave on the unit
            // circle): then T is no solvent. Its backward error in the quadratic says which.
            let r = fro((am + &a0.dot(&t) + &ap.dot(&t.dot(&t))).view());
            let ft = fro(t.view());
            let size = fro(am.view()) + fro(a0.view()) * ft + fro(ap.view()) * ft * ft;
            let tol = super::RICCATI_TOLERANCE.max(4e5 * crate::scalar::eps::<A>());
            if r.is_nan() || r > tol * size {
                break;
            }
            // with ν = 0 a propagating wave (|μ| = 1) may still pass, its direction arbitrary
            // (measured: |μ| = 1 − 5e-8 and the receptance's imaginary part of the wrong
            // sign): refused. With damping the decaying solvent is unique and the reduction
            // converges to it.
            if !undamped {
                return Ok(t);
            }
            use ndarray_linalg::EigVals;
            let radius = t
                .eigvals()
                .map_err(|_| Error::Singular {
                    what: "cyclic reduction: eigenvalues of the propagator",
                    omega,
                })?
                .iter()
                .map(|m| crate::scalar::to_f64::<A>(m.abs()))
                .fold(0.0, f64::max);
            if radius < 1.0 - UNIT_CIRCLE {
                return Ok(t);
            }
            break;
        }
    }
    Err(Error::Singular {
        what: "cyclic reduction did not converge (a wave on the unit circle: undamped propagation)",
        omega,
    })
}

/// `(P_a, P_b)` of the condensed cell `cond`, by cyclic reduction (module documentation).
///
/// # Errors
/// [`Error::Singular`] when the reduction does not converge (a wave with `|μ| = 1`) or meets a
/// singular block.
/// `undamped`: the cell has no loss (ν = 0), so that a wave near the unit circle is a
/// propagating one, which the reduction cannot orient.
pub(super) fn semi_infinite<A: Field>(
    cond: &Condensed<A>,
    undamped: bool,
) -> Result<(Array2<A>, Array2<A>)> {
    let n = cond.n;
    let k = &cond.kff;
    let kaa = k.slice(s![..n, ..n]).to_owned();
    let kab = k.slice(s![..n, n..]).to_owned();
    let kba = k.slice(s![n.., ..n]).to_owned();
    let kbb = k.slice(s![n.., n..]).to_owned();
    let a0 = &kaa + &kbb;
    let ta = solvent(&kba, &a0, &kab, cond.omega, undamped)?;
    let tb = solvent(&kab, &a0, &kba, cond.omega, undamped)?;
    let pa = &kaa + &kab.dot(&ta);
    let pb = &kbb + &kba.dot(&tb);
    Ok((pa, pb))
}
