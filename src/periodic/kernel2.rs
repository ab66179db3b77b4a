//! The two-dof-interface specialisation of eqs 12–15 (every Euler–Bernoulli track cell: a rail
//! node's deflection and rotation on each face), on fixed-size stack arrays. It computes the
//! same quantities as [`super::Condensed`], [`super::Waves`] and [`super::InfiniteChain`], by an
//! algorithm that differs where a 2-dof interface allows it:
//!
//! - **Condensation (eq. 12)** by in-place Gaussian elimination of the interior on a stack
//!   matrix, the point loads riding along as extra columns; the clamped-interior flexibility
//!   between points accumulates as `Σ ṽ_k w̃_k / d_k`.
//! - **Palindromic dispersion (eq. 13).** Waves `u_k = μ^k x` satisfy
//!   `(K_abᵀ + μ K_0 + μ² K_ab) x = 0` with `K_0 = K_aa + K_bb`. Its determinant is a palindromic
//!   quartic `c₄μ⁴ + c₃μ³ + c₂μ² + c₃μ + c₄`, so with `λ = μ + 1/μ` it is the quadratic
//!   `c₄λ² + c₃λ + (c₂ − 2c₄) = 0`, and each λ gives the pair `μ, 1/μ` of `μ² − λμ + 1 = 0`.
//!   On the unit circle (ν = 0) the right-going member is the one with positive power flow
//!   `(ω/2) Im(xᴴ p)`, as in [`super::Waves`].
//! - **Semi-infinite stiffnesses without eigenvectors (eq. 11b).** The right-going subspace of
//!   `S` is the range of `(S − μ₃I)(S − μ₄I)` (μ₃, μ₄ the left-going eigenvalues), so
//!   `P_a = W₂ W₁⁻¹` from the pair of columns of `W` with the best-conditioned top block;
//!   likewise `P_b`. This keeps the digits where μ₁ ≈ μ₂ (Fig. 4).
//! - **Loaded cell (eq. 14)** by a 4×4 LU with the point loads as right-hand sides, and
//!   **propagation (eq. 15)** by binary powers of the 2×2 propagators `T_a`, `T_b`.
//!
//! The coupled model's plan chooses this kernel once per model; where it declines a frequency
//! (a pivot too small for elimination without LAPACK's safeguards) the caller is told, and the
//! LAPACK path solves that frequency.

// Dense fixed-size kernels: explicit index arithmetic (as in LAPACK) reads better here than
// iterator chains over several arrays at once.
#![allow(clippy::needless_range_loop)]

use super::PeriodicCell;
use crate::error::{Error, Result};
use crate::linalg::small::{add2, cabs1, inv2, lu_solve, mul2, mul4, mv2, neg2, t2, M2};
use crate::scalar::{re, to_f64, Field};

/// Largest cell (dofs) the kernel takes: 2 + 2 interface dofs and up to 28 interior ones
/// (up to 14 Euler–Bernoulli elements per span).
pub const MAX_CELL_DOFS: usize = 32;

/// Number of load/observation points (a vehicle's four contacts).
pub(crate) const POINTS: usize = 4;

/// Binary powers of the propagators kept: points up to 2^24 cells apart.
const MAX_POW: usize = 24;

/// The condensed cell at one frequency: face blocks, condensed point loads, clamped-interior
/// flexibility between the points.
struct FaceBlocks<A: Field> {
    kaa: M2<A>,
    kab: M2<A>,
    kba: M2<A>,
    kbb: M2<A>,
    loads: [[A; 4]; POINTS],
    gint: [[A; POINTS]; POINTS],
}

/// The frequency-independent data of the kernel: `e^{iν}K` and `M` of the cell in the order
/// [a, b, i], and the four points (cell index, shape vector in the order [a, b, i]).
#[derive(Debug, Clone)]
pub(crate) struct TwoDofKernel<A: Field> {
    nd: usize,
    ek: [[A; MAX_CELL_DOFS]; MAX_CELL_DOFS],
    m: [[A::Real; MAX_CELL_DOFS]; MAX_CELL_DOFS],
    cells: [i64; POINTS],
    shapes: [[A::Real; MAX_CELL_DOFS]; POINTS],
    tau: f64,
}

impl<A: Field> TwoDofKernel<A> {
    /// Why the kernel cannot take `cell` with points in `cells`, or `None` when it can.
    pub(crate) fn unsuitable(cell: &PeriodicCell<A>, cells: &[i64; POINTS]) -> Option<String> {
        let nd = cell.dofs();
        if cell.interface_dofs() != 2 {
            return Some(format!(
                "the cell has {} interface dofs (the kernel takes 2)",
                cell.interface_dofs()
            ));
        }
        if nd > MAX_CELL_DOFS {
            return Some(format!(
                "the cell has {nd} dofs (the kernel takes at most {MAX_CELL_DOFS})"
            ));
        }
        let span =
            cells.iter().max().copied().unwrap_or(0) - cells.iter().min().copied().unwrap_or(0);
        if span >= 1 << MAX_POW {
            return Some(format!(
                "points {span} cells apart (the kernel takes fewer than 2^{MAX_POW})"
            ));
        }
        None
    }

    /// The kernel for `cell` and the points `cells[j]` with shape vectors `shapes[j]` (over the
    /// cell's dofs in their original order).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `solver` when [`unsuitable`](Self::unsuitable) says why.
    pub(crate) fn new(
        cell: &PeriodicCell<A>,
        cells: [i64; POINTS],
        shapes: &[Vec<f64>; POINTS],
    ) -> Result<Self> {
        if let Some(reason) = Self::unsuitable(cell, &cells) {
            return Err(Error::InvalidInput {
                name: "solver",
                reason: format!("the two-dof kernel cannot take this model: {reason}"),
            });
        }
        let nd = cell.dofs();
        let (d0, mm) = (cell.damped_stiffness(), cell.mass()); // [a, b, i] order
        let mut ek = [[A::zero(); MAX_CELL_DOFS]; MAX_CELL_DOFS];
        let mut m = [[re::<A>(0.0); MAX_CELL_DOFS]; MAX_CELL_DOFS];
        for r in 0..nd {
            for c in 0..nd {
                ek[r][c] = d0[[r, c]];
                m[r][c] = mm[[r, c]].re();
            }
        }
        let perm = cell.perm();
        let mut sh = [[re::<A>(0.0); MAX_CELL_DOFS]; POINTS];
        for (w, orig) in shapes.iter().enumerate() {
            for (pos, &old) in perm.iter().enumerate() {
                sh[w][pos] = re::<A>(orig[old]);
            }
        }
        Ok(Self {
            nd,
            ek,
            m,
            cells,
            shapes: sh,
            tau: crate::scalar::eps::<A>().sqrt(),
        })
    }

    /// The receptance matrix `G[i][j]` between the points (the response at point `i` to a unit
    /// load at point `j`) at `omega` (rad/s, validated by the caller): eqs 12–15 for a two-dof
    /// interface. No heap allocation.
    ///
    /// # Errors
    /// [`Error::Singular`] where an elimination meets a pivot too small for this kernel (the
    /// LAPACK path of [`super::InfiniteChain`] has the safeguards for those frequencies).
    #[inline]
    pub(crate) fn receptance(&self, omega: f64) -> Result<[[A; POINTS]; POINTS]> {
        let sing = |what| Error::Singular { what, omega };
        let w2 = re::<A>(omega * omega);
        // the condensation works on a stack matrix sized to the cell (tiers of 8, 16, 32 dofs)
        let FaceBlocks {
            kaa,
            kab,
            kba,
            kbb,
            loads,
            gint,
        } = match self.nd {
            0..=8 => self.condense::<8, 12>(w2, omega)?,
            9..=16 => self.condense::<16, 20>(w2, omega)?,
            _ => self.condense::<MAX_CELL_DOFS, { MAX_CELL_DOFS + POINTS }>(w2, omega)?,
        };
        // transfer matrix, scaled by κ
        let kab_inv = inv2(&kab).ok_or_else(|| sing("K_ab"))?;
        let kappa = {
            let s: f64 = kab.iter().flatten().map(|z| to_f64::<A>(z.square())).sum();
            (s.sqrt() / 2.0).max(f64::MIN_POSITIVE)
        };
        let kap = re::<A>(kappa);
        let saa = neg2(&mul2(&kab_inv, &kaa));
        let sab = kab_inv;
        let sba = neg2(&add2(&kba, &mul2(&kbb, &saa)));
        let sbb = neg2(&mul2(&kbb, &kab_inv));
        let mut s = [[A::zero(); 4]; 4];
        for i in 0..2 {
            for j in 0..2 {
                s[i][j] = saa[i][j];
                s[i][j + 2] = sab[i][j].mul_real(kap);
                s[i + 2][j] = sba[i][j].div_real(kap);
                s[i + 2][j + 2] = sbb[i][j];
            }
        }
        // palindromic quadratic for λ = μ + 1/μ
        let (p, q, r) = (t2(&kab), add2(&kaa, &kbb), kab);
        let c4 = r[0][0] * r[1][1] - r[0][1] * r[1][0];
        let c3 = q[0][0] * r[1][1] + r[0][0] * q[1][1] - q[0][1] * r[1][0] - r[0][1] * q[1][0];
        let c2 = p[0][0] * r[1][1] + q[0][0] * q[1][1] + r[0][0] * p[1][1]
            - (p[0][1] * r[1][0] + q[0][1] * q[1][0] + r[0][1] * p[1][0]);
        let (a2, b2, cc) = (c4, c3, c2 - c4 - c4);
        let disc = (b2 * b2 - a2 * cc * A::from_real(re::<A>(4.0))).sqrt();
        let qq = if (b2.conj() * disc).re() >= re::<A>(0.0) {
            -(b2 + disc)
        } else {
            -(b2 - disc)
        } * A::from_real(re::<A>(0.5));
        if qq == A::zero() || a2 == A::zero() {
            return Err(sing("dispersion quadratic"));
        }
        let lams = [qq / a2, cc / qq];
        let two = A::from_real(re::<A>(2.0));
        let four = A::from_real(re::<A>(4.0));
        let mut mu = [A::zero(); 2];
        for (k, &lam) in lams.iter().enumerate() {
            let sq = (lam * lam - four).sqrt();
            let (m1, m2) = ((lam + sq) / two, (lam - sq) / two);
            // the smaller of the pair computed without cancellation: μ_small = 1/μ_big
            let (big, _) = if to_f64::<A>(m1.abs()) >= to_f64::<A>(m2.abs()) {
                (m1, m2)
            } else {
                (m2, m1)
            };
            let small = A::one() / big;
            let lnr = to_f64::<A>(small.abs()).ln();
            mu[k] = if lnr.abs() > self.tau {
                small
            } else {
                // on the unit circle: the one whose power flow (ω/2) Im(xᴴ p) is positive
                let pick = |m: A| -> f64 {
                    let inv_m = A::one() / m;
                    let mm: M2<A> = std::array::from_fn(|i| {
                        std::array::from_fn(|j| p[i][j] * inv_m + q[i][j] + r[i][j] * m)
                    });
                    let x =
                        if cabs1(mm[0][0]) + cabs1(mm[0][1]) >= cabs1(mm[1][0]) + cabs1(mm[1][1]) {
                            [-mm[0][1], mm[0][0]]
                        } else {
                            [mm[1][1], -mm[1][0]]
                        };
                    let f = mv2(
                        &add2(
                            &kaa,
                            &[
                                [kab[0][0] * m, kab[0][1] * m],
                                [kab[1][0] * m, kab[1][1] * m],
                            ],
                        ),
                        x,
                    );
                    to_f64::<A>((x[0].conj() * f[0] + x[1].conj() * f[1]).im())
                };
                if pick(small) >= pick(big) {
                    small
                } else {
                    big
                }
            };
        }
        let left = [A::one() / mu[0], A::one() / mu[1]];
        // P_a, P_b from the ranges of (S − μ₃)(S − μ₄) and (S − μ₁)(S − μ₂)
        let s2 = mul4(&s, &s);
        let subspace = |e: [A; 2]| -> Option<M2<A>> {
            let (sum, prod) = (e[0] + e[1], e[0] * e[1]);
            let mut w = [[A::zero(); 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    w[i][j] = s2[i][j] - sum * s[i][j];
                }
                w[i][i] += prod;
            }
            let norm = |j: usize| {
                (0..4)
                    .map(|i| to_f64::<A>(w[i][j].square()))
                    .sum::<f64>()
                    .sqrt()
            };
            let mut best = (0usize, 1usize, -1.0);
            for j in 0..4 {
                for k in (j + 1)..4 {
                    let det = w[0][j] * w[1][k] - w[0][k] * w[1][j];
                    let sc = norm(j) * norm(k);
                    let v = if sc > 0.0 { cabs1(det) / sc } else { 0.0 };
                    if v > best.2 {
                        best = (j, k, v);
                    }
                }
            }
            let (j, k, _) = best;
            let w1 = [[w[0][j], w[0][k]], [w[1][j], w[1][k]]];
            let w2m = [[w[2][j], w[2][k]], [w[3][j], w[3][k]]];
            Some(mul2(&w2m, &inv2(&w1)?))
        };
        let pa_s = subspace(left).ok_or_else(|| sing("wave basis X_a"))?;
        let pb_s = subspace(mu).ok_or_else(|| sing("wave basis X_b"))?;
        let pa: M2<A> = std::array::from_fn(|i| std::array::from_fn(|j| pa_s[i][j].mul_real(kap)));
        let pb: M2<A> = std::array::from_fn(|i| std::array::from_fn(|j| -pb_s[i][j].mul_real(kap)));
        // loaded cell: Z q_w = L_w for the four wheel loads
        let mut z = [[A::zero(); 4 + POINTS]; 4];
        for i in 0..2 {
            for j in 0..2 {
                z[i][j] = kaa[i][j] + pb[i][j];
                z[i][j + 2] = kab[i][j];
                z[i + 2][j] = kba[i][j];
                z[i + 2][j + 2] = kbb[i][j] + pa[i][j];
            }
        }
        for (w, l) in loads.iter().enumerate() {
            for i in 0..4 {
                z[i][4 + w] = l[i];
            }
        }
        if !lu_solve(&mut z, 4, POINTS) {
            return Err(sing("loaded-cell stiffness"));
        }
        let ta = neg2(&mul2(
            &inv2(&add2(&kbb, &pa)).ok_or_else(|| sing("K_bb + P_a"))?,
            &kba,
        ));
        let tb = neg2(&mul2(
            &inv2(&add2(&kaa, &pb)).ok_or_else(|| sing("K_aa + P_b"))?,
            &kab,
        ));
        let maxd = {
            let mut m = 0i64;
            for i in 0..POINTS {
                for j in 0..POINTS {
                    m = m.max((self.cells[i] - self.cells[j]).abs());
                }
            }
            m
        };
        let bits = (64 - (maxd as u64).leading_zeros()) as usize;
        let mut pow_a = [[[A::zero(); 2]; 2]; MAX_POW];
        let mut pow_b = [[[A::zero(); 2]; 2]; MAX_POW];
        pow_a[0] = ta;
        pow_b[0] = tb;
        for k in 1..bits.max(1) {
            pow_a[k] = mul2(&pow_a[k - 1], &pow_a[k - 1]);
            pow_b[k] = mul2(&pow_b[k - 1], &pow_b[k - 1]);
        }
        let apply = |pw: &[M2<A>; MAX_POW], mut v: [A; 2], mut e: i64| -> [A; 2] {
            let mut k = 0;
            while e > 0 {
                if e & 1 == 1 {
                    v = mv2(&pw[k], v);
                }
                e >>= 1;
                k += 1;
            }
            v
        };
        let mut g = [[A::zero(); POINTS]; POINTS];
        for j in 0..POINTS {
            let qa = [z[0][4 + j], z[1][4 + j]];
            let qb = [z[2][4 + j], z[3][4 + j]];
            for i in 0..POINTS {
                let l = &loads[i];
                let dd = self.cells[i] - self.cells[j];
                g[i][j] = if dd == 0 {
                    l[0] * qa[0] + l[1] * qa[1] + l[2] * qb[0] + l[3] * qb[1] + gint[i][j]
                } else if dd > 0 {
                    let ul = apply(&pow_a, qb, dd - 1);
                    let ur = mv2(&ta, ul);
                    l[0] * ul[0] + l[1] * ul[1] + l[2] * ur[0] + l[3] * ur[1]
                } else {
                    let ur = apply(&pow_b, qa, -dd - 1);
                    let ul = mv2(&tb, ur);
                    l[0] * ul[0] + l[1] * ul[1] + l[2] * ur[0] + l[3] * ur[1]
                };
            }
        }
        Ok(g)
    }

    /// Static condensation of the interior into the 2×2 face blocks (eq. 12), on a stack matrix
    /// of `N` rows and `C = N + 4` columns (the four wheel loads ride along as extra columns),
    /// accumulating the clamped-interior flexibility between wheel loads
    /// (`v_iᵀ D_ii⁻¹ w_i = Σ ṽ_k w̃_k / d_k`).
    #[inline]
    fn condense<const N: usize, const C: usize>(
        &self,
        w2: A::Real,
        omega: f64,
    ) -> Result<FaceBlocks<A>> {
        let nd = self.nd;
        let sing = |what| Error::Singular { what, omega };
        // D = e^{iν}K − ω²M, and the four wheel loads as extra columns
        let mut d = [[A::zero(); C]; N];
        for r in 0..nd {
            for c in 0..nd {
                d[r][c] = self.ek[r][c] - A::from_real(self.m[r][c] * w2);
            }
            for w in 0..POINTS {
                d[r][N + w] = A::from_real(self.shapes[w][r]);
            }
        }
        // static condensation of the interior (rows/cols 4..nd), accumulating the clamped
        // interior flexibility between wheel loads (v_iᵀ D_ii⁻¹ w_i = Σ ṽ_k w̃_k / d_k)
        let mut gint = [[A::zero(); POINTS]; POINTS];
        for k in (4..nd).rev() {
            let piv = d[k][k];
            let rowscale = (0..nd).map(|c| cabs1(d[k][c])).fold(0.0, f64::max);
            if cabs1(piv).is_nan() || cabs1(piv) <= 1e-10 * rowscale {
                return Err(sing("interior of the cell (pivot)"));
            }
            let inv = A::one() / piv;
            for i in 0..POINTS {
                for j in 0..POINTS {
                    gint[i][j] += d[k][N + i] * d[k][N + j] * inv;
                }
            }
            for r in 0..k {
                let l = d[r][k] * inv;
                if l == A::zero() {
                    continue;
                }
                for c in 0..k {
                    let t = d[k][c];
                    d[r][c] -= l * t;
                }
                for w in 0..POINTS {
                    let t = d[k][N + w];
                    d[r][N + w] -= l * t;
                }
            }
        }
        let blk = |r0: usize, c0: usize| -> M2<A> {
            [
                [d[r0][c0], d[r0][c0 + 1]],
                [d[r0 + 1][c0], d[r0 + 1][c0 + 1]],
            ]
        };
        Ok(FaceBlocks {
            kaa: blk(0, 0),
            kab: blk(0, 2),
            kba: blk(2, 0),
            kbb: blk(2, 2),
            loads: std::array::from_fn(|w| std::array::from_fn(|r| d[r][N + w])),
            gint,
        })
    }
}
