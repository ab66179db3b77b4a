//! The allocation-free per-frequency core for track cells with two interface dofs (a rail node's
//! deflection and rotation: every cell of [`crate::track`]), checked against the general LAPACK
//! path of [`crate::coupled`] by property tests.
//!
//! What it exploits:
//! - **Palindromic dispersion.** Waves `u_k = μ^k x` satisfy `(K_abᵀ + μ K_0 + μ² K_ab) x = 0`
//!   with `K_0 = K_aa + K_bb` (equilibrium of an interface). Its determinant is a palindromic
//!   quartic `c₄μ⁴ + c₃μ³ + c₂μ² + c₃μ + c₄`, so with `λ = μ + 1/μ` it is the quadratic
//!   `c₄λ² + c₃λ + (c₂ − 2c₄) = 0`, and each λ gives the pair `μ, 1/μ` of `μ² − λμ + 1 = 0`.
//! - **Subspaces without eigenvectors.** The right-going subspace of `S` is the range of
//!   `(S − μ₃I)(S − μ₄I)` (μ₃, μ₄ the left-going eigenvalues), so `P_a = W₂ W₁⁻¹` from the pair of
//!   columns of `W` with the best-conditioned top block; likewise `P_b`. No eigenvector is
//!   needed, which keeps the digits where μ₁ ≈ μ₂ (Fig. 4).
//! - **Binary powers** of the 2×2 propagators `T_a`, `T_b` for wheels many cells apart.
//! - Fixed-size stack arrays and in-place elimination: no heap allocation per frequency.
//!
//! Where a pivot is too small for elimination without the general path's safeguards, the fast
//! path returns an error and the caller ([`FastCoupled::transfer_or_general`]) uses the general
//! path instead.

// Dense fixed-size kernels: explicit index arithmetic (as in LAPACK) reads better here than
// iterator chains over several arrays at once.
#![allow(clippy::needless_range_loop)]

use crate::coupled::{CoupledModel, TrackModel, Transfer, OUTPUTS, WHEELS};
use crate::error::{Error, Result};
use crate::scalar::{re, to_f64, Field};
use crate::vehicle::{VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::Array2;

/// Largest cell (dofs) the fast path takes: 2 + 2 interface dofs and up to 28 interior ones
/// (up to 14 elements per span).
pub const MAX_CELL_DOFS: usize = 32;

/// Binary powers of the propagators kept: wheels up to 2^24 cells apart.
const MAX_POW: usize = 24;

type M2<A> = [[A; 2]; 2];
type M4<A> = [[A; 4]; 4];

/// |re| + |im|: the pivot measure of LAPACK's complex routines (`cabs1`), without `hypot`.
#[inline]
fn cabs1<A: Field>(z: A) -> f64 {
    to_f64::<A>(z.re()).abs() + to_f64::<A>(z.im()).abs()
}

#[inline]
fn mul2<A: Field>(a: &M2<A>, b: &M2<A>) -> M2<A> {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

#[inline]
fn mv2<A: Field>(a: &M2<A>, v: [A; 2]) -> [A; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

#[inline]
fn inv2<A: Field>(a: &M2<A>) -> Option<M2<A>> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let scale = cabs1(a[0][0]) * cabs1(a[1][1]) + cabs1(a[0][1]) * cabs1(a[1][0]);
    let d = cabs1(det);
    if d.is_nan() || d <= 16.0 * crate::scalar::eps::<A>() * scale || !d.is_finite() {
        return None;
    }
    let inv = A::one() / det;
    Some([
        [a[1][1] * inv, -a[0][1] * inv],
        [-a[1][0] * inv, a[0][0] * inv],
    ])
}

#[inline]
fn add2<A: Field>(a: &M2<A>, b: &M2<A>) -> M2<A> {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}

#[inline]
fn neg2<A: Field>(a: &M2<A>) -> M2<A> {
    [[-a[0][0], -a[0][1]], [-a[1][0], -a[1][1]]]
}

#[inline]
fn t2<A: Field>(a: &M2<A>) -> M2<A> {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

fn mul4<A: Field>(a: &M4<A>, b: &M4<A>) -> M4<A> {
    let mut c = [[A::zero(); 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            let aik = a[i][k];
            for j in 0..4 {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

/// In-place LU with partial pivoting of an `n × n` leading block, then solves for `m` right-hand
/// sides stored as columns `n..n+m` of the same rows. Returns false on a (numerically) zero pivot.
fn lu_solve<A: Field, const R: usize, const C: usize>(
    a: &mut [[A; C]; R],
    n: usize,
    m: usize,
) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut best = cabs1(a[k][k]);
        for (i, row) in a.iter().enumerate().take(n).skip(k + 1) {
            let v = cabs1(row[k]);
            if v > best {
                best = v;
                p = i;
            }
        }
        if best.is_nan() || best <= 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            a.swap(p, k);
        }
        let inv = A::one() / a[k][k];
        for i in (k + 1)..n {
            let l = a[i][k] * inv;
            if l == A::zero() {
                continue;
            }
            for j in (k + 1)..(n + m) {
                let t = a[k][j];
                a[i][j] -= l * t;
            }
        }
    }
    for j in n..(n + m) {
        for k in (0..n).rev() {
            let mut s = a[k][j];
            for c in (k + 1)..n {
                s -= a[k][c] * a[c][j];
            }
            a[k][j] = s / a[k][k];
        }
    }
    true
}

/// The condensed cell at one frequency: face blocks, condensed wheel loads, clamped-interior
/// flexibility between wheel loads.
struct Condensed<A: Field> {
    kaa: M2<A>,
    kab: M2<A>,
    kba: M2<A>,
    kbb: M2<A>,
    loads: [[A; 4]; WHEELS],
    gint: [[A; WHEELS]; WHEELS],
}

/// The frequency-independent data of the fast path for a [`CoupledModel`] on the symplectic
/// track.
#[derive(Debug, Clone)]
pub struct FastCoupled<A: Field> {
    nd: usize,
    ek: [[A; MAX_CELL_DOFS]; MAX_CELL_DOFS],
    m: [[A::Real; MAX_CELL_DOFS]; MAX_CELL_DOFS],
    cells: [i64; WHEELS],
    shapes: [[A::Real; MAX_CELL_DOFS]; WHEELS],
    kv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    cv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    mv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    kh_inv: A,
    tau: f64,
    general: CoupledModel<A>,
}

impl<A: Field> FastCoupled<A> {
    /// Prepares the fast path for `model`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the model is not on the symplectic track, or its cell has
    /// other than 2 interface dofs or more than [`MAX_CELL_DOFS`] dofs.
    pub fn new(model: &CoupledModel<A>) -> Result<Self> {
        let cell = model.track().cell();
        let nd = cell.dofs();
        if model.track_model() != TrackModel::Symplectic
            || cell.interface_dofs() != 2
            || nd > MAX_CELL_DOFS
        {
            return Err(Error::InvalidInput {
                name: "model",
                reason: format!(
                    "the fast path needs the symplectic track with 2 interface dofs and at most {MAX_CELL_DOFS} cell dofs (got {} and {nd})",
                    cell.interface_dofs()
                ),
            });
        }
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
        let mut cells = [0i64; WHEELS];
        let mut shapes = [[re::<A>(0.0); MAX_CELL_DOFS]; WHEELS];
        let track = model.track();
        for (w, &x) in model.wheel_positions().iter().enumerate() {
            let (c, xi) = track.locate(x);
            cells[w] = c;
            // the track's shape vector (original order), permuted to [a, b, i]
            let orig = track.rail_shape(xi);
            for (pos, &old) in perm.iter().enumerate() {
                shapes[w][pos] = re::<A>(orig[old]);
            }
        }
        let span =
            cells.iter().max().copied().unwrap_or(0) - cells.iter().min().copied().unwrap_or(0);
        if span >= 1 << MAX_POW {
            return Err(Error::InvalidInput {
                name: "model",
                reason: format!("wheels {span} cells apart: the fast path takes up to 2^{MAX_POW}"),
            });
        }
        let v = model.vehicle();
        for a in [v.stiffness(), v.damping(), v.mass()] {
            for i in 0..WHEELS {
                for j in 0..WHEELS {
                    if i != j && a[[WHEEL_DOF0 + i, WHEEL_DOF0 + j]] != 0.0 {
                        return Err(Error::InvalidInput {
                            name: "model",
                            reason: "the fast path needs wheelsets coupled only through the bogies"
                                .into(),
                        });
                    }
                }
            }
        }
        let conv = |a: &Array2<f64>| {
            let mut o = [[re::<A>(0.0); VEHICLE_DOFS]; VEHICLE_DOFS];
            for r in 0..VEHICLE_DOFS {
                for c in 0..VEHICLE_DOFS {
                    o[r][c] = re::<A>(a[[r, c]]);
                }
            }
            o
        };
        Ok(Self {
            nd,
            ek,
            m,
            cells,
            shapes,
            kv: conv(v.stiffness()),
            cv: conv(v.damping()),
            mv: conv(v.mass()),
            kh_inv: A::from_real(re::<A>(1.0 / v.contact_stiffness())),
            tau: crate::scalar::eps::<A>().sqrt(),
            general: model.clone(),
        })
    }

    /// The transfer matrix at `omega` (rad/s) as a fixed-size array `[output][input]` (rows as
    /// [`Transfer`]). No heap allocation.
    ///
    /// # Errors
    /// [`Error::Singular`] where the fast path's elimination meets a tiny pivot (use
    /// [`transfer_or_general`](Self::transfer_or_general) to fall back).
    pub fn transfer_array(&self, omega: f64) -> Result<[[A; WHEELS]; OUTPUTS]> {
        let g = self.rail_receptance_array(omega)?;
        self.couple_array(omega, &g)
    }

    /// The rail receptance matrix `G` between the four contact points at `omega`, m/N.
    ///
    /// # Errors
    /// As [`transfer_array`](Self::transfer_array).
    pub fn rail_receptance_array(&self, omega: f64) -> Result<[[A; WHEELS]; WHEELS]> {
        let sing = |what| Error::Singular { what, omega };
        let w2 = re::<A>(omega * omega);
        // the condensation works on a stack matrix sized to the cell (tiers of 8, 16, 32 dofs)
        let Condensed {
            kaa,
            kab,
            kba,
            kbb,
            loads,
            gint,
        } = match self.nd {
            0..=8 => self.condense::<8, 12>(w2, omega)?,
            9..=16 => self.condense::<16, 20>(w2, omega)?,
            _ => self.condense::<MAX_CELL_DOFS, { MAX_CELL_DOFS + WHEELS }>(w2, omega)?,
        };
        // transfer matrix, scaled by κ
        let kab_inv = inv2(&kab).ok_or_else(|| sing("K_ab (fast path)"))?;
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
            return Err(sing("dispersion quadratic (fast path)"));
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
        let pa_s = subspace(left).ok_or_else(|| sing("wave basis X_a (fast path)"))?;
        let pb_s = subspace(mu).ok_or_else(|| sing("wave basis X_b (fast path)"))?;
        let pa: M2<A> = std::array::from_fn(|i| std::array::from_fn(|j| pa_s[i][j].mul_real(kap)));
        let pb: M2<A> = std::array::from_fn(|i| std::array::from_fn(|j| -pb_s[i][j].mul_real(kap)));
        // loaded cell: Z q_w = L_w for the four wheel loads
        let mut z = [[A::zero(); 4 + WHEELS]; 4];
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
        if !lu_solve(&mut z, 4, WHEELS) {
            return Err(sing("loaded-cell stiffness (fast path)"));
        }
        let ta = neg2(&mul2(
            &inv2(&add2(&kbb, &pa)).ok_or_else(|| sing("K_bb + P_a (fast path)"))?,
            &kba,
        ));
        let tb = neg2(&mul2(
            &inv2(&add2(&kaa, &pb)).ok_or_else(|| sing("K_aa + P_b (fast path)"))?,
            &kab,
        ));
        let maxd = {
            let mut m = 0i64;
            for i in 0..WHEELS {
                for j in 0..WHEELS {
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
        let mut g = [[A::zero(); WHEELS]; WHEELS];
        for j in 0..WHEELS {
            let qa = [z[0][4 + j], z[1][4 + j]];
            let qb = [z[2][4 + j], z[3][4 + j]];
            for i in 0..WHEELS {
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
    fn condense<const N: usize, const C: usize>(
        &self,
        w2: A::Real,
        omega: f64,
    ) -> Result<Condensed<A>> {
        let nd = self.nd;
        let sing = |what| Error::Singular { what, omega };
        // D = e^{iν}K − ω²M, and the four wheel loads as extra columns
        let mut d = [[A::zero(); C]; N];
        for r in 0..nd {
            for c in 0..nd {
                d[r][c] = self.ek[r][c] - A::from_real(self.m[r][c] * w2);
            }
            for w in 0..WHEELS {
                d[r][N + w] = A::from_real(self.shapes[w][r]);
            }
        }
        // static condensation of the interior (rows/cols 4..nd), accumulating the clamped
        // interior flexibility between wheel loads (v_iᵀ D_ii⁻¹ w_i = Σ ṽ_k w̃_k / d_k)
        let mut gint = [[A::zero(); WHEELS]; WHEELS];
        for k in (4..nd).rev() {
            let piv = d[k][k];
            let rowscale = (0..nd).map(|c| cabs1(d[k][c])).fold(0.0, f64::max);
            if cabs1(piv).is_nan() || cabs1(piv) <= 1e-10 * rowscale {
                return Err(sing("interior of the cell (fast path pivot)"));
            }
            let inv = A::one() / piv;
            for i in 0..WHEELS {
                for j in 0..WHEELS {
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
                for w in 0..WHEELS {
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
        Ok(Condensed {
            kaa: blk(0, 0),
            kab: blk(0, 2),
            kba: blk(2, 0),
            kbb: blk(2, 2),
            loads: std::array::from_fn(|w| std::array::from_fn(|r| d[r][N + w])),
            gint,
        })
    }

    /// Receptance coupling of the vehicle with the rail receptance `g` (eqs 17, 22).
    fn couple_array(
        &self,
        omega: f64,
        g: &[[A; WHEELS]; WHEELS],
    ) -> Result<[[A; WHEELS]; OUTPUTS]> {
        let sing = |what| Error::Singular { what, omega };
        let w2 = re::<A>(omega * omega);
        // vehicle: H_v[:, wheels], the responses to unit wheel loads. The wheel block of K_v^d
        // is diagonal (a wheelset touches only its bogie), so the wheels are eliminated first and
        // a 6×6 Schur complement S = A − B D⁻¹ Bᵀ is solved for u = −S⁻¹ B D⁻¹; then
        // w = D⁻¹ − D⁻¹ Bᵀ u.
        let om = re::<A>(omega);
        let mut kd = [[A::zero(); VEHICLE_DOFS]; VEHICLE_DOFS];
        for r in 0..VEHICLE_DOFS {
            for c in 0..VEHICLE_DOFS {
                kd[r][c] = A::complex(self.kv[r][c] - self.mv[r][c] * w2, self.cv[r][c] * om);
            }
        }
        let n6 = WHEEL_DOF0;
        let mut dinv = [A::zero(); WHEELS];
        for w in 0..WHEELS {
            let d = kd[n6 + w][n6 + w];
            if cabs1(d).is_nan() || cabs1(d) == 0.0 {
                return Err(sing("vehicle wheelset block (fast path)"));
            }
            dinv[w] = A::one() / d;
        }
        let mut sch = [[A::zero(); WHEEL_DOF0 + WHEELS]; WHEEL_DOF0];
        for r in 0..n6 {
            for c in 0..n6 {
                sch[r][c] = kd[r][c];
            }
            for w in 0..WHEELS {
                let b = kd[r][n6 + w];
                if b == A::zero() {
                    continue;
                }
                let bd = b * dinv[w];
                for c in 0..n6 {
                    sch[r][c] -= bd * kd[n6 + w][c];
                }
                sch[r][n6 + w] = -bd;
            }
        }
        if !lu_solve(&mut sch, n6, WHEELS) {
            return Err(sing("vehicle dynamic stiffness (fast path)"));
        }
        let mut hv = [[A::zero(); WHEELS]; VEHICLE_DOFS];
        for r in 0..n6 {
            for k in 0..WHEELS {
                hv[r][k] = sch[r][n6 + k];
            }
        }
        for i in 0..WHEELS {
            for k in 0..WHEELS {
                let mut s = A::zero();
                for r in 0..n6 {
                    s += kd[n6 + i][r] * hv[r][k];
                }
                hv[n6 + i][k] = -dinv[i] * s;
            }
            hv[n6 + i][i] += dinv[i];
        }
        // contact system (G + H_ww + I/k_h) H_f = I
        let mut a = [[A::zero(); 2 * WHEELS]; WHEELS];
        for i in 0..WHEELS {
            for j in 0..WHEELS {
                a[i][j] = g[i][j] + hv[WHEEL_DOF0 + i][j];
            }
            a[i][i] += self.kh_inv;
            a[i][WHEELS + i] = A::one();
        }
        if !lu_solve(&mut a, WHEELS, WHEELS) {
            return Err(sing("wheel-rail contact system (fast path)"));
        }
        let mut h = [[A::zero(); WHEELS]; OUTPUTS];
        for c in 0..WHEELS {
            for r in 0..VEHICLE_DOFS {
                let mut s = A::zero();
                for k in 0..WHEELS {
                    s += hv[r][k] * a[k][WHEELS + c];
                }
                h[r][c] = s;
            }
            for i in 0..WHEELS {
                h[VEHICLE_DOFS + i][c] = a[i][WHEELS + c];
                let mut s = A::zero();
                for k in 0..WHEELS {
                    s += g[i][k] * a[k][WHEELS + c];
                }
                h[VEHICLE_DOFS + WHEELS + i][c] = -s;
            }
        }
        if h.iter().flatten().any(|&x| !crate::scalar::finite(x)) {
            return Err(Error::NonFinite {
                what: "transfer matrix (fast path)",
                omega,
            });
        }
        Ok(h)
    }

    /// The transfer matrix at `omega` as a [`Transfer`], by the fast path or, where it declines,
    /// the general path.
    ///
    /// # Errors
    /// As [`CoupledModel::transfer`].
    pub fn transfer_or_general(&self, omega: f64) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        match self.transfer_array(omega) {
            Ok(h) => Ok(Transfer {
                omega,
                h: Array2::from_shape_fn((OUTPUTS, WHEELS), |(r, c)| h[r][c]),
            }),
            Err(_) => self.general.transfer(omega),
        }
    }

    /// Auto-PSDs (per rad/s) of all 18 outputs' rows at `omega` into `out`, with the scaling of
    /// [`crate::coupled::Response::psd_factor`] left to the caller: `|Σ_j h_rj r̃_j|²` for the
    /// pseudo excitation of eq. 9. No heap allocation.
    ///
    /// # Errors
    /// As [`transfer_array`](Self::transfer_array).
    pub fn auto_psd_into(
        &self,
        omega: f64,
        lags: &[f64; WHEELS],
        s_tilde: f64,
        out: &mut [f64; OUTPUTS],
    ) -> Result<()> {
        let h = self.transfer_array(omega)?;
        let r = s_tilde.max(0.0).sqrt();
        let pseudo: [A; WHEELS] = std::array::from_fn(|j| {
            let ph = -omega * lags[j];
            A::complex(re::<A>(r * ph.cos()), re::<A>(r * ph.sin()))
        });
        for (o, row) in out.iter_mut().zip(h.iter()) {
            let mut y = A::zero();
            for j in 0..WHEELS {
                y += row[j] * pseudo[j];
            }
            *o = to_f64::<A>(y.square());
        }
        Ok(())
    }
}

impl<A: Field> FastCoupled<A> {
    /// One-sided PSDs (per rad/s) of every output row at the frequencies `f_hz` (Hz) under the
    /// irregularity `spectrum` at `speed` (m/s), into `out[row][k]` (preallocated by the caller,
    /// `OUTPUTS` rows of `f_hz.len()`), scaled as the rows' displacements, forces per wheelset
    /// and rail displacements (multiply by [`crate::coupled::Response::psd_factor`] for
    /// velocities, accelerations and per-wheel forces). The loop makes no heap allocation.
    ///
    /// # Errors
    /// As [`transfer_array`](Self::transfer_array); a frequency the fast path declines is an
    /// error here (use [`crate::coupled::CoupledModel::psd`] for the general path).
    ///
    /// # Panics
    /// If `out` does not have `OUTPUTS` rows of `f_hz.len()` values.
    pub fn psd_into(
        &self,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        speed: f64,
        lags: &[f64; WHEELS],
        f_hz: &[f64],
        out: &mut [Vec<f64>],
    ) -> Result<()> {
        assert_eq!(out.len(), OUTPUTS, "one output row per transfer row");
        let mut row = [0.0; OUTPUTS];
        for (k, &f) in f_hz.iter().enumerate() {
            let omega = 2.0 * std::f64::consts::PI * f;
            self.auto_psd_into(omega, lags, spectrum.temporal_psd(omega, speed), &mut row)?;
            for (o, v) in out.iter_mut().zip(row) {
                o[k] = v;
            }
        }
        Ok(())
    }
}
