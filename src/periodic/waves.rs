//! The wave basis μ, 1/μ, X_a, N_a, X_b, N_b and the semi-infinite stiffnesses P_a, P_b
//! (eqs 11, 13), by LAPACK: the implementation for interfaces of any size.

use super::*;
use crate::error::{Error, Result};
use crate::linalg::{all_finite, eye, fro, inv};
use crate::scalar::{re, to_f64, Field};
use ndarray::{s, Array1, Array2};
use ndarray_linalg::{Eig, SVD};

/// The wave basis of a cell at one frequency (eqs 11, 13).
#[derive(Debug, Clone)]
pub struct Waves<A: Field> {
    pub(super) cond: Condensed<A>,
    pub(super) s: Array2<A>,
    pub(super) s_scaled: Array2<A>,
    pub(super) kappa: f64,
    pub(super) mu: Array1<A>,
    pub(super) mu_left: Array1<A>,
    pub(super) xa: Array2<A>,
    pub(super) na: Array2<A>,
    pub(super) xb: Array2<A>,
    pub(super) nb: Array2<A>,
    pub(super) pa: Array2<A>,
    pub(super) pb: Array2<A>,
}

/// How far from the unit circle (in `|ln|μ||`) a wave is taken as propagating and classified by
/// its power flow: `√ε`, or the rounding of the eigenvalues of S, ~`ε max|μ|` (with a margin
/// of 100), where that is larger — in c32 near a clamped-span resonance an undamped
/// propagating wave measured `|μ| = 1.0005`, against `√ε = 3.5e-4`, and was taken for a
/// growing one — at most 1e-2. Used by [`Waves`] and the two-dof kernel alike.
pub(crate) fn unit_circle_width(eps: f64, mu_max: f64) -> f64 {
    eps.sqrt().max((100.0 * eps * mu_max).min(1e-2))
}

impl<A: Field> Waves<A> {
    /// Computes the waves from a condensed cell.
    ///
    /// # Errors
    /// As [`PeriodicCell::waves`].
    ///
    /// In single precision (`c32`) the split is computed in double precision from the given
    /// blocks (promoted exactly) and rounded: see [`single`](super::single).
    pub fn from_condensed(cond: Condensed<A>) -> Result<Self> {
        if crate::scalar::eps::<A>() > 1e-10 {
            return super::single::waves_in_double(super::single::promote_condensed(&cond));
        }
        Self::split(cond)
    }

    /// The split of [`from_condensed`](Self::from_condensed) in the scalar type's own
    /// arithmetic.
    fn split(cond: Condensed<A>) -> Result<Self> {
        let n = cond.n;
        let omega = cond.omega;
        let s = cond.transfer_matrix()?;
        // Scale the force half of the state so that both halves are O(1):
        // S' = diag(I, I/κ) S diag(I, κI).
        let kappa = (fro(cond.kab().view()) / n as f64).max(f64::MIN_POSITIVE);
        let kap = re::<A>(kappa);
        let mut ss = s.clone();
        for r in 0..2 * n {
            for c in 0..2 * n {
                if r < n && c >= n {
                    ss[[r, c]] = ss[[r, c]].mul_real(kap);
                } else if r >= n && c < n {
                    ss[[r, c]] = ss[[r, c]].div_real(kap);
                }
            }
        }
        if !all_finite(&ss) {
            return Err(Error::NonFinite {
                what: "transfer matrix",
                omega,
            });
        }
        let (lam, vecs) = ss.eig()?;
        // Classify: modulus first, power flow on the unit circle ([`unit_circle_width`]).
        let eps = crate::scalar::eps::<A>();
        let rho = lam.iter().map(|z| to_f64::<A>(z.abs())).fold(0.0, f64::max);
        let tau = unit_circle_width(eps, rho);
        let keys: Vec<f64> = (0..2 * n)
            .map(|j| {
                let lnr = to_f64::<A>(lam[j].abs()).ln();
                if lnr.abs() > tau {
                    return lnr;
                }
                let x = vecs.slice(s![..n, j]);
                let f = vecs.slice(s![n.., j]);
                let xf: A = x.iter().zip(f.iter()).map(|(a, b)| a.conj() * *b).sum();
                let nx = x
                    .iter()
                    .map(|z| to_f64::<A>(z.square()))
                    .sum::<f64>()
                    .sqrt();
                let nf = f
                    .iter()
                    .map(|z| to_f64::<A>(z.square()))
                    .sum::<f64>()
                    .sqrt();
                let p = to_f64::<A>(xf.im()) / (nx * nf).max(f64::MIN_POSITIVE);
                if p.abs() > tau {
                    -0.5 * tau * p.signum()
                } else {
                    lnr
                }
            })
            .collect();
        let mut order: Vec<usize> = (0..2 * n).collect();
        order.sort_by(|&i, &j| keys[i].total_cmp(&keys[j]));
        let right: Vec<usize> = order[..n].to_vec();
        // Pair each right-going μ with the left-going eigenvalue nearest to 1/μ.
        let mut left_pool: Vec<usize> = order[n..].to_vec();
        let mut left = Vec::with_capacity(n);
        for &r in &right {
            let (pos, _) = left_pool
                .iter()
                .enumerate()
                .map(|(p, &l)| (p, to_f64::<A>((lam[l] * lam[r] - A::one()).abs())))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("left pool is not empty");
            left.push(left_pool.swap_remove(pos));
        }
        let pick = |idx: &[usize]| -> (Array1<A>, Array2<A>, Array2<A>) {
            let mu = Array1::from_iter(idx.iter().map(|&j| lam[j]));
            let x = Array2::from_shape_fn((n, idx.len()), |(r, c)| vecs[[r, idx[c]]]);
            let f =
                Array2::from_shape_fn((n, idx.len()), |(r, c)| vecs[[n + r, idx[c]]].mul_real(kap));
            (mu, x, f)
        };
        let (mu, xa, na) = pick(&right);
        let (mu_left, xb, nb) = pick(&left);
        // The right-going waves decay (|μ| ≤ 1, = 1 within rounding on the unit circle). Where
        // S is too ill-conditioned for its eigenvalues to mean anything (|μ_min| far below
        // ε^{1/2}: e.g. a rail mass of 1e27 kg/m), the split comes out violating this; refuse it
        // rather than return waves that grow.
        // (against √ε, not the widened circle: a split that keeps |μ| = 1.07 is refused)
        if mu
            .iter()
            .any(|z| to_f64::<A>(z.abs()) > 1.0 + 10.0 * eps.sqrt())
        {
            return Err(Error::Singular {
                what: "wave split (transfer matrix S too ill-conditioned: a right-going |mu| > 1; use PeriodicCell::solve_by_reduction)",
                omega,
            });
        }
        // Semi-infinite stiffnesses from orthonormal bases of the invariant subspaces.
        // P_a from the right-going subspace, the range of W = ∏(S − μ_left): it annihilates
        // S's growing waves, the dominant ones, which loses nothing.
        let w = annihilator(&ss, &mu_left);
        let pa = subspace_stiffness(&w, n, omega)?.mapv(|z| z.mul_real(kap));
        // P_b from the left-going subspace, two ways, and the one that satisfies the chain's
        // own equation P_b = K_bb + K_ba T_b better is kept: (i) the range of
        // ∏(S⁻¹ − μ_left) = −J Wᵀ J (S⁻¹ = −J Sᵀ J for a symplectic S), which again
        // annihilates dominant eigenvalues; (ii) the range of ∏(S − μ), which annihilates S's
        // smallest eigenvalues against its norm and keeps ~κ(S) ε (in c32 near 3 kHz on an
        // exact span, κ(S) ~ 3e5, it kept no digit). (i) needs S symplectic to working
        // precision, which a cell near an undamped interior resonance is not (its condensed
        // blocks ~1/(λ − ω²) cancel in S): there (ii) is the accurate one.
        let stiffness_b = |w: &Array2<A>| -> Result<Array2<A>> {
            Ok(-subspace_stiffness(w, n, omega)?.mapv(|z| z.mul_real(kap)))
        };
        let dual = stiffness_b(&symplectic_inverse(&w));
        let direct = stiffness_b(&annihilator(&ss, &mu));
        let (kaa, kab, kba, kbb) = (cond.kaa(), cond.kab(), cond.kba(), cond.kbb());
        let error_b = |pb: &Array2<A>| riccati_error(&kbb, &kba, &kab, &kaa, pb, omega);
        let pb = match (dual, direct) {
            (Ok(d), Ok(r)) => {
                if error_b(&r) < error_b(&d) {
                    r
                } else {
                    d
                }
            }
            (Ok(d), Err(_)) => d,
            (Err(_), Ok(r)) => r,
            (Err(e), Err(_)) => return Err(e),
        };
        Ok(Self {
            cond,
            s,
            s_scaled: ss,
            kappa,
            mu,
            mu_left,
            xa,
            na,
            xb,
            nb,
            pa,
            pb,
        })
    }

    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.cond.omega
    }
    /// The condensed cell.
    pub fn condensed(&self) -> &Condensed<A> {
        &self.cond
    }
    /// The transfer matrix `S(ω)` (eq. 12).
    pub fn transfer_matrix(&self) -> &Array2<A> {
        &self.s
    }
    /// The `n` right-going propagation constants μ (|μ| ≤ 1, strictly when ν > 0), in the
    /// order of increasing |μ|.
    pub fn mu(&self) -> &Array1<A> {
        &self.mu
    }
    /// Their partners, the eigenvalues ≈ 1/μ of the left-going waves, in the same order.
    pub fn mu_left(&self) -> &Array1<A> {
        &self.mu_left
    }
    /// `X_a`: displacement parts of the right-going eigenvectors (columns), eq. 13.
    pub fn xa(&self) -> &Array2<A> {
        &self.xa
    }
    /// `N_a`: force parts of the right-going eigenvectors, eq. 13.
    pub fn na(&self) -> &Array2<A> {
        &self.na
    }
    /// `X_b`: displacement parts of the left-going eigenvectors, eq. 13.
    pub fn xb(&self) -> &Array2<A> {
        &self.xb
    }
    /// `N_b`: force parts of the left-going eigenvectors, eq. 13.
    pub fn nb(&self) -> &Array2<A> {
        &self.nb
    }
    /// `P_a = N_a X_a⁻¹`: dynamic stiffness of the chain to the right of an interface (eq. 11b).
    pub fn pa(&self) -> &Array2<A> {
        &self.pa
    }
    /// `P_b = −N_b X_b⁻¹`: dynamic stiffness of the chain to the left of an interface (eq. 11b).
    pub fn pb(&self) -> &Array2<A> {
        &self.pb
    }

    /// 2-norm condition number of `X_a` with unit columns: large where μ1 ≈ μ2 (the paper's
    /// Fig. 4), which is why `P_a`, `P_b` are not computed from `X_a⁻¹` here.
    pub fn xa_condition(&self) -> f64 {
        condition_unit_columns(&self.xa)
    }

    /// The transfer matrix in the scaled state `(u, p/κ)`, `S' = diag(I, I/κ) S diag(I, κI)`,
    /// which is symplectic as well and has entries of order one; κ is
    /// [`force_scale`](Self::force_scale).
    pub fn scaled_transfer_matrix(&self) -> &Array2<A> {
        &self.s_scaled
    }

    /// The force scale κ (N/m, the mean size of `K_ab`) of [`scaled_transfer_matrix`](Self::scaled_transfer_matrix).
    pub fn force_scale(&self) -> f64 {
        self.kappa
    }

    /// `‖S'ᵀJS' − J‖_F / ‖S'‖_F²` of the scaled transfer matrix: zero for an exactly
    /// symplectic `S`. (The unscaled `S` mixes metres and newtons, and its norm would hide the
    /// residual.)
    pub fn symplectic_residual(&self) -> f64 {
        symplectic_residual(&self.s_scaled)
    }
}

/// `‖SᵀJS − J‖_F / ‖S‖_F²` for a `2n × 2n` matrix `S`, `J = [[0, I], [−I, 0]]`.
pub fn symplectic_residual<A: Field>(s: &Array2<A>) -> f64 {
    let n = s.nrows() / 2;
    let mut j = Array2::<A>::zeros((2 * n, 2 * n));
    for i in 0..n {
        j[[i, n + i]] = A::one();
        j[[n + i, i]] = -A::one();
    }
    let r = s.t().dot(&j).dot(s) - &j;
    let ns = fro(s.view());
    fro(r.view()) / (ns * ns)
}

/// The backward error of a semi-infinite stiffness in the chain's own equation: for `P_a`,
/// `‖K_aa + K_ab T_a − P_a‖ / (‖K_aa‖ + ‖K_ab‖ ‖T_a‖ + ‖P_a‖)` with `T_a = −(K_bb + P_a)⁻¹ K_ba`
/// (arguments `k_aa, k_ab, k_ba, k_bb, p_a`); for `P_b` the faces swapped. Infinite where
/// `K_bb + P_a` is singular, NaN propagated.
pub(crate) fn riccati_error<A: Field>(
    k_self: &Array2<A>,
    k_cross: &Array2<A>,
    k_back: &Array2<A>,
    k_other: &Array2<A>,
    p: &Array2<A>,
    omega: f64,
) -> f64 {
    let Ok(z) = inv(&(k_other + p), "K + P", omega) else {
        return f64::INFINITY;
    };
    let t = -z.dot(k_back);
    riccati_residual(k_self, k_cross, &t, p)
}

/// `‖K + K' T − P‖ / (‖K‖ + ‖K'‖ ‖T‖ + ‖P‖)`, Frobenius: the backward error of `P` in
/// `P = K + K' T` (relative to the size of the terms, so that a cell whose condensed blocks are
/// huge — an undamped interior resonance — is not judged by cancellation).
pub(crate) fn riccati_residual<A: Field>(
    k: &Array2<A>,
    kt: &Array2<A>,
    t: &Array2<A>,
    p: &Array2<A>,
) -> f64 {
    let r = fro((k + &kt.dot(t) - p).view());
    r / (fro(k.view()) + fro(kt.view()) * fro(t.view()) + fro(p.view()))
}

/// Where entry `(r, c)` of `S⁻¹ = −J Sᵀ J` comes from in a `2n × 2n` symplectic `S`: its row,
/// its column, and whether it changes sign (`[[A, B], [C, D]]⁻¹ = [[Dᵀ, −Bᵀ], [−Cᵀ, Aᵀ]]`).
pub(crate) fn symplectic_inverse_entry(n: usize, r: usize, c: usize) -> (usize, usize, bool) {
    let (ri, ci) = (r % n, c % n);
    match (r < n, c < n) {
        (true, true) => (n + ci, n + ri, false),
        (true, false) => (ci, n + ri, true),
        (false, true) => (n + ci, ri, true),
        (false, false) => (ci, ri, false),
    }
}

/// `S⁻¹ = −J Sᵀ J` of a symplectic `S` (exact: no inversion, the entries of `S` rearranged).
fn symplectic_inverse<A: Field>(s: &Array2<A>) -> Array2<A> {
    let n = s.nrows() / 2;
    Array2::from_shape_fn((2 * n, 2 * n), |(r, c)| {
        let (i, j, negate) = symplectic_inverse_entry(n, r, c);
        if negate {
            -s[[i, j]]
        } else {
            s[[i, j]]
        }
    })
}

fn condition_unit_columns<A: Field>(x: &Array2<A>) -> f64 {
    let mut xn = x.clone();
    for mut col in xn.columns_mut() {
        let nrm = col
            .iter()
            .map(|z| to_f64::<A>(z.square()))
            .sum::<f64>()
            .sqrt();
        if nrm > 0.0 {
            col.mapv_inplace(|z| z.div_real(re::<A>(nrm)));
        }
    }
    match xn.svd(false, false) {
        Ok((_, sv, _)) => {
            let smax = to_f64::<A>(sv[0]);
            let smin = to_f64::<A>(sv[sv.len() - 1]);
            if smin > 0.0 {
                smax / smin
            } else {
                f64::INFINITY
            }
        }
        Err(_) => f64::INFINITY,
    }
}

/// `∏_j (S − other_j I)`, scaled to O(1) as it is formed: its range is the invariant subspace
/// of `S` complementary to the eigenvalues `other`.
fn annihilator<A: Field>(s: &Array2<A>, other: &Array1<A>) -> Array2<A> {
    let id = eye::<A>(s.nrows());
    let mut w = id.clone();
    for &l in other.iter() {
        w = w.dot(&(s - &id.mapv(|z| z * l)));
        // keep the product O(1)
        let nw = fro(w.view());
        if nw > 0.0 && nw.is_finite() {
            w.mapv_inplace(|z| z.div_real(re::<A>(nw)));
        }
    }
    w
}

/// `Q₂ Q₁⁻¹` where `[Q₁; Q₂]` (`n` columns) is an orthonormal basis of the range of `w`
/// (`2n × 2n`, rank `n`).
fn subspace_stiffness<A: Field>(w: &Array2<A>, n: usize, omega: f64) -> Result<Array2<A>> {
    let (u, _, _) = w.svd(true, false)?;
    let u = u.expect("U was requested");
    let q1 = u.slice(s![..n, ..n]).to_owned();
    let q2 = u.slice(s![n.., ..n]).to_owned();
    let q1i = inv(&q1, "wave basis X (no semi-infinite stiffness)", omega)?;
    Ok(q2.dot(&q1i))
}
