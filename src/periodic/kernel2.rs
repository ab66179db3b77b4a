//! The two-dof-interface specialisation of eqs 12–15 (every Euler–Bernoulli track cell: a rail
//! node's deflection and rotation on each face), on fixed-size stack arrays. It computes the
//! same quantities as [`super::Condensed`], [`super::Waves`] and [`super::InfiniteChain`], by an
//! algorithm that differs where a 2-dof interface allows it:
//!
//! - **Condensation (eq. 12)** without an elimination per frequency: the static condensation
//!   `K_ff − K_fi K_ii⁻¹ K_if` (and its mass terms, the point loads, the clamped-interior
//!   flexibility between points) is computed once, by a pivoted LU in f64, and the frequency
//!   enters through the clamped-interior modes (`K_ii φ = λ M_ii φ`, once, Jacobi-scaled):
//!   `D_ii⁻¹ = e^{−iν}K_ii⁻¹ + Σ_k φ_k φ_kᵀ ω² / (e^{iν}λ_k (e^{iν}λ_k − ω²))` — exact, and the
//!   correction vanishes as ω², so the low-frequency digits are the static condensation's
//!   (`e^{iν}` stands for the damping factor on `K`: `cos ν + i(ω/ω_ref) sin ν` when viscous). The
//!   cost per frequency is linear in the number of interior dofs (8 elements per span cost
//!   1.2× one). The condensation is computed in f64 for both scalars, from the
//!   double-precision `K` and `M` where the cell keeps them (a track's cell); a cell whose
//!   static condensation or modes are not representable is left to LAPACK (the plan says
//!   why). (From a `c32` cell's `f32`-rounded data the coupled model's `c32` transfer was beyond
//!   5e-3 of `c64` in 5561 of 100 000 cases of the ±90 % envelope, up to 4.7 — supports ×0.1,
//!   0.054 m spans of four elements, 208 Hz — without a word; from the `f64` data, at most 3.1e-6, each row
//!   relative to its `c64` norm.)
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
//! - **Loaded cell (eq. 14)** by eliminating face b with `(K_bb + P_a)⁻¹` (which `T_a` needs
//!   too), the point loads as right-hand sides, and **propagation (eq. 15)** by binary powers
//!   of the 2×2 propagator `T_a`: each pair of points is computed once, from its left point to
//!   its right one, and mirrored (reciprocity: `G` is complex-symmetric).
//!
//! - **An exact span** between the faces (a frequency-dependent element,
//!   [`super::ExactSpan`]) adds its `D(ω)` to the condensed face blocks; its points load the
//!   faces through the span's dynamic shape functions and add the span's clamped response to
//!   the same-cell terms, all from one [`super::ExactSpan::evaluate`] per frequency.
//!
//! The coupled model's plan chooses this kernel once per model; where it declines a frequency
//! (an undamped clamped-interior resonance, `λ_k = ω²`, or a face block too ill-conditioned for
//! elimination without LAPACK's safeguards) the caller is told, and the LAPACK path solves that
//! frequency.

// Dense fixed-size kernels: explicit index arithmetic (as in LAPACK) reads better here than
// iterator chains over several arrays at once.
#![allow(clippy::needless_range_loop)]

use super::PeriodicCell;
use crate::error::{Error, Result};
use crate::linalg::small::{add2, cabs1, csqrt, inv2, mul2, mul4, mv2, neg2, norm2, t2, M2};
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
struct FaceBlocks {
    kaa: M2<C64>,
    kab: M2<C64>,
    kba: M2<C64>,
    kbb: M2<C64>,
    loads: [[C64; 4]; POINTS],
    gint: [[C64; POINTS]; POINTS],
}

type C64 = num_complex::Complex64;

/// A `Complex64` as the scalar `A` (rounded for `c32`).
#[inline]
fn to_a<A: Field>(z: C64) -> A {
    A::complex(re::<A>(z.re), re::<A>(z.im))
}

/// Most interior dofs of a cell the kernel takes.
const MAX_INTERIOR: usize = MAX_CELL_DOFS - 4;

/// The frequency-independent data of the kernel, in the order [a, b, i] of the cell: the static
/// condensation of the interior and its mass terms, the clamped-interior modes
/// (`K_ii φ_k = λ_k M_ii φ_k`, `Φᵀ M_ii Φ = I`) projected on the faces and on the points, and
/// the four points' cells.
#[derive(Debug, Clone)]
pub(crate) struct TwoDofKernel<A: Field> {
    ni: usize,
    /// ν and how it damps `K`: the factor `η(ω)` on `K` (`e^{iν}`, or `cos ν + i(ω/ω_ref) sin ν`).
    nu: f64,
    damping: super::CellDamping,
    /// `e^{iν}`, the factor of hysteretic damping.
    eiv: C64,
    _scalar: std::marker::PhantomData<A>,
    /// The static condensation `K_ff − K_fi K_ii⁻¹ K_if`.
    ks: [[f64; 4]; 4],
    /// `M_ff − K_fi K_ii⁻¹ M_if − M_fi K_ii⁻¹ K_if`.
    mc: [[f64; 4]; 4],
    /// `M_fi K_ii⁻¹ M_if`.
    q: [[f64; 4]; 4],
    /// Per point: `s_f − K_fi K_ii⁻¹ s_i` and `M_fi K_ii⁻¹ s_i`.
    ls: [[f64; 4]; POINTS],
    lm: [[f64; 4]; POINTS],
    /// `s_iᵀ K_ii⁻¹ s_i` between points.
    gs: [[f64; POINTS]; POINTS],
    /// `λ_k`.
    lam: [f64; MAX_INTERIOR],
    /// `K_fi Φ` and `M_fi Φ` (face rows).
    kfp: [[f64; MAX_INTERIOR]; 4],
    mfp: [[f64; MAX_INTERIOR]; 4],
    /// `S_iᵀ Φ` (one row per point).
    spp: [[f64; MAX_INTERIOR]; POINTS],
    cells: [i64; POINTS],
    /// The cell's exact span and the points' places in it, if the cell has one.
    exact: Option<ExactPoints>,
}

/// The points of a cell with an exact span: their places in it and the pairs of points in the
/// same cell, whose clamped response the span gives.
#[derive(Debug, Clone)]
struct ExactPoints {
    span: std::sync::Arc<dyn super::ExactSpan>,
    xs: [f64; POINTS],
    /// `(observed, loaded)`, for every ordered pair of points in the same cell.
    pairs: [(usize, usize); POINTS * POINTS],
    npairs: usize,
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
    ///
    /// With an exact span in the cell, `exact_xi` gives each point's place in it (m from the
    /// left face) and `shapes` are not used: the span's dynamic shape functions carry the
    /// points' loads to the faces.
    pub(crate) fn new(
        cell: &PeriodicCell<A>,
        cells: [i64; POINTS],
        shapes: &[Vec<f64>; POINTS],
        exact_xi: Option<[f64; POINTS]>,
    ) -> Result<Self> {
        if let Some(reason) = Self::unsuitable(cell, &cells) {
            return Err(Error::InvalidInput {
                name: "solver",
                reason: format!("the two-dof kernel cannot take this model: {reason}"),
            });
        }
        let nd = cell.dofs();
        let ni = nd - 4;
        // K and M as f64 in the order [a, b, i]: the double-precision data the cell was
        // rounded from where it keeps them (a track's cell), else the scalar type's, promoted
        // exactly. From the `f32` data a `c32` kernel was up to 4.7 off `c64` (module docs).
        let (kk, mm) = (cell.stiffness(), cell.mass());
        let double = cell.double.clone();
        let k = |r: usize, c: usize| match &double {
            Some(km) => km.0[[r, c]],
            None => to_f64::<A>(kk[[r, c]].re()),
        };
        let m = |r: usize, c: usize| match &double {
            Some(km) => km.1[[r, c]],
            None => to_f64::<A>(mm[[r, c]].re()),
        };
        let perm = cell.perm();
        let fail = |why: String| Error::InvalidInput {
            name: "solver",
            reason: format!("the two-dof kernel cannot take this model: {why}"),
        };
        let exact = match (cell.exact.clone(), exact_xi) {
            (None, _) => None,
            (Some(span), Some(xs)) => {
                let mut pairs = [(0, 0); POINTS * POINTS];
                let mut npairs = 0;
                for o in 0..POINTS {
                    for l in 0..POINTS {
                        if cells[o] == cells[l] {
                            pairs[npairs] = (o, l);
                            npairs += 1;
                        }
                    }
                }
                Some(ExactPoints {
                    span,
                    xs,
                    pairs,
                    npairs,
                })
            }
            (Some(_), None) => {
                return Err(fail(
                    "the cell has an exact span but the points are not placed in it".into(),
                ))
            }
        };
        // the points of an exact span load the faces through its shape functions only
        let has_exact = exact.is_some();
        let shape = |w: usize, pos: usize| {
            if has_exact {
                0.0
            } else {
                shapes[w][perm[pos]]
            }
        };
        // clamped-interior modes, in f64 whatever A is
        let (lam, phi) = if ni == 0 {
            (ndarray::Array1::zeros(0), ndarray::Array2::zeros((0, 0)))
        } else {
            use ndarray_linalg::{EighInto, UPLO};
            // Jacobi scaling first (M's diagonal to 1): the rail's rotational masses are
            // orders of magnitude below the sleeper's, and the Cholesky reduction of the
            // generalised problem loses ε κ(M) otherwise
            let sc: Vec<f64> = (0..ni).map(|i| 1.0 / m(4 + i, 4 + i).sqrt()).collect();
            let kii =
                ndarray::Array2::from_shape_fn((ni, ni), |(r, c)| k(4 + r, 4 + c) * sc[r] * sc[c]);
            let mii =
                ndarray::Array2::from_shape_fn((ni, ni), |(r, c)| m(4 + r, 4 + c) * sc[r] * sc[c]);
            let (lam, (mut phi, _)) = (kii, mii).eigh_into(UPLO::Lower).map_err(|e| {
                fail(format!(
                    "the interior mass is not positive definite or its modes failed ({e})"
                ))
            })?;
            for (i, mut row) in phi.rows_mut().into_iter().enumerate() {
                row *= sc[i];
            }
            (lam, phi)
        };
        if lam.iter().chain(phi.iter()).any(|x| !x.is_finite()) {
            return Err(fail("the interior modes are not finite".into()));
        }
        // static parts, once, by a pivoted LU of K_ii in f64
        let solve_k = |rhs: ndarray::Array2<f64>| -> Result<ndarray::Array2<f64>> {
            if ni == 0 {
                return Ok(rhs);
            }
            use ndarray_linalg::{FactorizeInto, Solve};
            let kii = ndarray::Array2::from_shape_fn((ni, ni), |(r, c)| k(4 + r, 4 + c));
            let lu = kii
                .factorize_into()
                .map_err(|e| fail(format!("the interior stiffness is singular ({e})")))?;
            let mut out = rhs.clone();
            for (j, col) in rhs.columns().into_iter().enumerate() {
                let x = lu
                    .solve(&col.to_owned())
                    .map_err(|e| fail(format!("the interior stiffness is singular ({e})")))?;
                out.column_mut(j).assign(&x);
            }
            Ok(out)
        };
        let kif = solve_k(ndarray::Array2::from_shape_fn((ni, 4), |(i, a)| {
            k(4 + i, a)
        }))?;
        let mif = solve_k(ndarray::Array2::from_shape_fn((ni, 4), |(i, a)| {
            m(4 + i, a)
        }))?;
        let sif = solve_k(ndarray::Array2::from_shape_fn((ni, POINTS), |(i, w)| {
            shape(w, 4 + i)
        }))?;
        let z = 0.0;
        let mut kern = Self {
            ni,
            nu: cell.loss_angle(),
            damping: cell.damping(),
            eiv: C64::from_polar(1.0, cell.loss_angle()),
            _scalar: std::marker::PhantomData,
            ks: [[z; 4]; 4],
            mc: [[z; 4]; 4],
            q: [[z; 4]; 4],
            ls: [[z; 4]; POINTS],
            lm: [[z; 4]; POINTS],
            gs: [[z; POINTS]; POINTS],
            lam: [z; MAX_INTERIOR],
            kfp: [[z; MAX_INTERIOR]; 4],
            mfp: [[z; MAX_INTERIOR]; 4],
            spp: [[z; MAX_INTERIOR]; POINTS],
            cells,
            exact,
        };
        let dot = |f: &dyn Fn(usize) -> f64, g: &dyn Fn(usize) -> f64| -> f64 {
            (0..ni).map(|i| f(i) * g(i)).sum()
        };
        let mut finite = true;
        for a in 0..4 {
            for b in 0..4 {
                let ks = k(a, b) - dot(&|i| k(a, 4 + i), &|i| kif[[i, b]]);
                let mc = m(a, b)
                    - dot(&|i| k(a, 4 + i), &|i| mif[[i, b]])
                    - dot(&|i| m(a, 4 + i), &|i| kif[[i, b]]);
                let q = dot(&|i| m(a, 4 + i), &|i| mif[[i, b]]);
                finite &= ks.is_finite() && mc.is_finite() && q.is_finite();
                kern.ks[a][b] = ks;
                kern.mc[a][b] = mc;
                kern.q[a][b] = q;
            }
            for j in 0..ni {
                kern.kfp[a][j] = dot(&|i| k(a, 4 + i), &|i| phi[[i, j]]);
                kern.mfp[a][j] = dot(&|i| m(a, 4 + i), &|i| phi[[i, j]]);
            }
        }
        for w in 0..POINTS {
            for a in 0..4 {
                let ls = shape(w, a) - dot(&|i| k(a, 4 + i), &|i| sif[[i, w]]);
                let lm = dot(&|i| m(a, 4 + i), &|i| sif[[i, w]]);
                finite &= ls.is_finite() && lm.is_finite();
                kern.ls[w][a] = ls;
                kern.lm[w][a] = lm;
            }
            for v in 0..POINTS {
                let gs = dot(&|i| shape(v, 4 + i), &|i| sif[[i, w]]);
                finite &= gs.is_finite();
                kern.gs[v][w] = gs;
            }
            for j in 0..ni {
                kern.spp[w][j] = dot(&|i| shape(w, 4 + i), &|i| phi[[i, j]]);
            }
        }
        for j in 0..ni {
            kern.lam[j] = lam[j];
        }
        let all_finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
        if !finite
            || !all_finite(&kern.lam)
            || !kern.kfp.iter().chain(&kern.mfp).all(|r| all_finite(r))
            || !kern.spp.iter().all(|r| all_finite(r))
        {
            return Err(fail(
                "its static condensation or modes are not representable".into(),
            ));
        }
        Ok(kern)
    }

    /// The receptance matrix `G[i][j]` between the points (the response at point `i` to a unit
    /// load at point `j`) at `omega` (rad/s, validated by the caller): eqs 12–15 for a two-dof
    /// interface. Complex-symmetric by construction (each pair computed once, by reciprocity;
    /// the LAPACK path computes both triangles, so the property tests check reciprocity there
    /// and this kernel's every entry against it). No heap allocation.
    ///
    /// # Errors
    /// [`Error::Singular`] at an undamped clamped-interior resonance or where an elimination
    /// of a face block meets a pivot too small for this kernel (the
    /// LAPACK path of [`super::InfiniteChain`] has the safeguards for those frequencies).
    #[inline]
    pub(crate) fn receptance(&self, omega: f64) -> Result<[[A; POINTS]; POINTS]> {
        // in double precision whatever `A` is (the condensation always was): the kernel is
        // scalar code, as fast in f64 as in f32, and its waves in f32 kept ~κ(S) ε₃₂ — near an
        // undamped clamped-span resonance the face blocks cancel in S and c32 answered 6 % off
        // without declining. G is rounded to `A` once.
        // (compiled twice, for the baseline and for AVX2: bit-identical, see `crate::isa`)
        let g = crate::isa::dispatch(
            #[inline(always)]
            || self.receptance_c64(omega),
        )?;
        Ok(g.map(|r| r.map(to_a::<A>)))
    }

    /// [`receptance`](Self::receptance) in double precision.
    #[inline(always)]
    fn receptance_c64(&self, omega: f64) -> Result<[[C64; POINTS]; POINTS]> {
        use ndarray_linalg::Scalar as _;
        use num_traits::{One as _, Zero as _};
        let sing = |what| Error::Singular { what, omega };

        let FaceBlocks {
            kaa,
            kab,
            kba,
            kbb,
            loads,
            gint,
        } = self.condense(omega)?;
        // Everything below works on the face blocks divided by κ, the power of two nearest
        // ‖K_ab‖ (exact scalings): S comes out with both halves of the state O(1), the
        // dispersion coefficients (quadratic in K) stay representable — their discriminant is
        // quartic in K: in f32 stiffnesses ~1e10 overflowed it (the c32 kernel answered G = 0
        // before it worked in f64), in f64 ~1e77 would, which validation accepts — and the
        // stiffnesses and loaded-cell solutions are those of K/κ, undone once on G.
        let kappa = {
            let m = [kab[0][0], kab[0][1], kab[1][0], kab[1][1]]
                .iter()
                .map(|&z| cabs1(z))
                .fold(0.0, f64::max);
            if !(m.is_finite() && m > 0.0) {
                return Err(sing("K_ab"));
            }
            // 2^e with |e| ≤ 1000: exactly representable, and so is 1/κ
            let e = m.log2().round().clamp(-1000.0, 1000.0) as i32;
            f64::from_bits(((e + 1023) as u64) << 52)
        };
        let unscale = re::<C64>(1.0 / kappa);
        let scaled = |k: &M2<C64>| -> M2<C64> {
            [
                [k[0][0].mul_real(unscale), k[0][1].mul_real(unscale)],
                [k[1][0].mul_real(unscale), k[1][1].mul_real(unscale)],
            ]
        };
        let (kaa, kab, kba, kbb) = (scaled(&kaa), scaled(&kab), scaled(&kba), scaled(&kbb));
        let kab_inv = inv2(&kab).ok_or_else(|| sing("K_ab"))?;
        let saa = neg2(&mul2(&kab_inv, &kaa));
        let sab = kab_inv;
        let sba = neg2(&add2(&kba, &mul2(&kbb, &saa)));
        let sbb = neg2(&mul2(&kbb, &kab_inv));
        let mut s = [[C64::zero(); 4]; 4];
        for i in 0..2 {
            for j in 0..2 {
                s[i][j] = saa[i][j];
                s[i][j + 2] = sab[i][j];
                s[i + 2][j] = sba[i][j];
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
        // (products and quotients by 2 and 4 as real scalings: exact, and a third of the work)
        let half = re::<C64>(0.5);
        let disc = csqrt(b2 * b2 - (a2 * cc).mul_real(re::<C64>(4.0)));
        let qq = if (b2.conj() * disc).re() >= re::<C64>(0.0) {
            -(b2 + disc)
        } else {
            -(b2 - disc)
        }
        .mul_real(half);
        if qq == C64::zero() || a2 == C64::zero() {
            return Err(sing("dispersion quadratic"));
        }
        let lams = [qq / a2, cc / qq];
        let four = C64::from_real(re::<C64>(4.0));
        let mut mu = [C64::zero(); 2];
        // the larger member of each pair, computed without cancellation: μ_small = 1/μ_big.
        // As m1 m2 = 1, |m1| ≥ |m2| exactly when |m1| ≥ 1 (either serves on the unit circle,
        // where the power flow below decides; |m1|² overflowing or underflowing still compares
        // right).
        let mut bigs = [C64::zero(); 2];
        for (big, lam) in bigs.iter_mut().zip(lams) {
            let sq = csqrt(lam * lam - four);
            let (m1, m2) = ((lam + sq).mul_real(half), (lam - sq).mul_real(half));
            *big = if norm2(m1) >= 1.0 { m1 } else { m2 };
        }
        // the unit circle's width, as in `super::Waves`
        let mu_max = norm2(bigs[0]).max(norm2(bigs[1])).sqrt();
        let tau = super::waves::unit_circle_width(crate::scalar::eps::<C64>(), mu_max);
        for (k, &big) in bigs.iter().enumerate() {
            let small = C64::one() / big;
            let lnr = -0.5 * norm2(big).ln();
            mu[k] = if lnr.abs() > tau {
                small
            } else {
                // on the unit circle: the one whose power flow (ω/2) Im(xᴴ p) is positive
                let k = [p, q, r, kaa, kab];
                if power_flow(&k, small) >= power_flow(&k, big) {
                    small
                } else {
                    big
                }
            };
        }
        let left = [C64::one() / mu[0], C64::one() / mu[1]];
        // P_a from the range of W = (S − μ₃)(S − μ₄), the right-going subspace; P_b from the
        // left-going one, the range of (S⁻¹ − μ₃)(S⁻¹ − μ₄) = −J Wᵀ J (S⁻¹ = −J Sᵀ J, as S is
        // symplectic). Both annihilate the growing waves of their matrix, which loses nothing;
        // the range of (S − μ₁)(S − μ₂) instead would annihilate S's smallest eigenvalues
        // against its norm, ~κ(S) ε (in f32 near 3 kHz, where κ(S) ~ 3e5, it lost them all).
        let s2 = mul4(&s, &s);
        let (sum, prod) = (left[0] + left[1], left[0] * left[1]);
        let mut w = [[C64::zero(); 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                w[i][j] = s2[i][j] - sum * s[i][j];
            }
            w[i][i] += prod;
        }
        let wb: [[C64; 4]; 4] = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let (i, j, negate) = super::waves::symplectic_inverse_entry(2, r, c);
                if negate {
                    -w[i][j]
                } else {
                    w[i][j]
                }
            })
        });
        let pa = subspace(&w).ok_or_else(|| sing("wave basis X_a"))?;
        let pb = neg2(&subspace(&wb).ok_or_else(|| sing("wave basis X_b"))?);
        let zbb_inv = inv2(&add2(&kbb, &pa)).ok_or_else(|| sing("K_bb + P_a"))?;
        let ta = neg2(&mul2(&zbb_inv, &kba));
        // loaded cell, Z q_w = L_w for the four wheel loads (eq. 14), with
        // Z = [[K_aa + P_b, K_ab], [K_ba, K_bb + P_a]], by eliminating face b (whose block
        // inverse T_a needs anyway): (K_aa + P_b + K_ab T_a) q_a = l_a − K_ab (K_bb + P_a)⁻¹ l_b,
        // then q_b = (K_bb + P_a)⁻¹ l_b + T_a q_a. (The face-a block is P_a + P_b by the chain's
        // own equation for P_a; it is formed from its terms, as elimination gives it.)
        let sa = add2(&add2(&kaa, &pb), &mul2(&kab, &ta));
        let sa_inv = inv2(&sa).ok_or_else(|| sing("loaded-cell stiffness"))?;
        let mut q = [([C64::zero(); 2], [C64::zero(); 2]); POINTS];
        for (qw, l) in q.iter_mut().zip(&loads) {
            let v = mv2(&zbb_inv, [l[2], l[3]]);
            let kv = mv2(&kab, v);
            let qa = mv2(&sa_inv, [l[0] - kv[0], l[1] - kv[1]]);
            let tq = mv2(&ta, qa);
            *qw = (qa, [v[0] + tq[0], v[1] + tq[1]]);
        }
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
        let mut pow_a = [[[C64::zero(); 2]; 2]; MAX_POW];
        pow_a[0] = ta;
        for k in 1..bits.max(1) {
            pow_a[k] = mul2(&pow_a[k - 1], &pow_a[k - 1]);
        }
        // reciprocity (the cell's dynamic stiffness is complex-symmetric, so G is): each pair
        // is computed once, from the load at its left point to the response at its right one
        // (T_a across the cells between), and mirrored
        let mut g = [[C64::zero(); POINTS]; POINTS];
        for i in 0..POINTS {
            for j in 0..=i {
                let (r, c) = if self.cells[i] >= self.cells[j] {
                    (i, j)
                } else {
                    (j, i)
                };
                let dd = self.cells[r] - self.cells[c];
                let (qa, qb) = q[c];
                let l = &loads[r];
                // (q solved K/κ: the faces' part of G divided by κ)
                let v = if dd == 0 {
                    (l[0] * qa[0] + l[1] * qa[1] + l[2] * qb[0] + l[3] * qb[1]).mul_real(unscale)
                        + gint[r][c]
                } else {
                    let ul = apply_power(&pow_a, qb, dd - 1);
                    let ur = mv2(&ta, ul);
                    (l[0] * ul[0] + l[1] * ul[1] + l[2] * ur[0] + l[3] * ur[1]).mul_real(unscale)
                };
                g[i][j] = v;
                g[j][i] = v;
            }
        }
        Ok(g)
    }

    /// Condensation of the interior into the 2×2 face blocks (eq. 12): the static condensation
    /// (exact, once) plus the dynamic correction by the clamped-interior modes. With
    /// `D_ii⁻¹ = e^{−iν}K_ii⁻¹ + Σ_k φ_k φ_kᵀ c_k`, `c_k = ω² / (e^{iν}λ_k (e^{iν}λ_k − ω²))`, and
    /// `B_k = D_fi φ_k = e^{iν}K_fi φ_k − ω² M_fi φ_k`,
    /// ```text
    ///   K_c = e^{iν}K_s − ω² M_c − ω⁴ e^{−iν} Q − Σ_k c_k B_k B_kᵀ
    ///   L_w = (s_f − K_fi K_ii⁻¹ s_i) + ω² e^{−iν} M_fi K_ii⁻¹ s_i − Σ_k c_k B_k (φ_kᵀ s_i)
    ///   g_int[v][w] = e^{−iν} s_iᵀ K_ii⁻¹ s_i + Σ_k c_k (φ_kᵀ s_v)(φ_kᵀ s_w)
    /// ```
    /// (`K_s`, `M_c`, `Q` as stored). The static terms carry the low-frequency digits the
    /// cancellation of `D_ff − D_fi D_ii⁻¹ D_if` would cost a modal sum; `c_k` vanishes as ω².
    #[inline(always)]
    fn condense(&self, omega: f64) -> Result<FaceBlocks> {
        let ni = self.ni;
        let w2 = omega * omega;
        let wc = C64::new(w2, 0.0);
        // η(ω) on K, and 1/η: e^{∓iν} for hysteretic damping
        let (eiv, emiv) = match self.damping {
            super::CellDamping::Hysteretic => (self.eiv, self.eiv.conj()),
            super::CellDamping::Viscous { .. } => {
                let (a, b) = self.damping.factor(self.nu, omega);
                let eta = C64::new(a, b);
                (eta, eta.inv())
            }
        };
        // the static parts, then the clamped-interior modes one at a time (no per-mode arrays:
        // nothing of MAX_INTERIOR size is cleared per frequency)
        let zero = C64::new(0.0, 0.0);
        let mut kc = [[zero; 4]; 4];
        for a in 0..4 {
            for e in a..4 {
                kc[a][e] =
                    eiv * self.ks[a][e] - wc * self.mc[a][e] - emiv * (w2 * w2 * self.q[a][e]);
            }
        }
        let mut loads = [[zero; 4]; POINTS];
        for w in 0..POINTS {
            for a in 0..4 {
                loads[w][a] = C64::new(self.ls[w][a], 0.0) + emiv * (w2 * self.lm[w][a]);
            }
        }
        let mut gint = [[zero; POINTS]; POINTS];
        for v in 0..POINTS {
            for w in v..POINTS {
                gint[v][w] = emiv * self.gs[v][w];
            }
        }
        for k in 0..ni {
            let el = eiv * self.lam[k];
            let d = el - wc;
            // a clamped-interior resonance of an undamped cell: r_k has no digits left
            let scale = self.lam[k].abs() + w2;
            if d.l1_norm().is_nan() || d.l1_norm() <= 1e-10 * scale {
                return Err(Error::Singular {
                    what: "interior of the cell (pivot)",
                    omega,
                });
            }
            let ck = wc / (el * d);
            let b: [C64; 4] = std::array::from_fn(|a| eiv * self.kfp[a][k] - wc * self.mfp[a][k]);
            let bc = b.map(|x| x * ck);
            for a in 0..4 {
                for e in a..4 {
                    kc[a][e] -= bc[a] * b[e];
                }
            }
            for w in 0..POINTS {
                for a in 0..4 {
                    loads[w][a] -= bc[a] * self.spp[w][k];
                }
            }
            for v in 0..POINTS {
                for w in v..POINTS {
                    gint[v][w] += ck * (self.spp[v][k] * self.spp[w][k]);
                }
            }
        }
        for a in 0..4 {
            for e in 0..a {
                kc[a][e] = kc[e][a];
            }
        }
        for v in 0..POINTS {
            for w in 0..v {
                gint[v][w] = gint[w][v];
            }
        }
        if let Some(ex) = &self.exact {
            // the span between the faces: its D joins the faces' blocks, its shape functions
            // are the points' loads, its clamped response their same-cell term
            let mut shapes = [[zero; 4]; POINTS];
            let mut clamped = [zero; POINTS * POINTS];
            let n = ex.npairs;
            let d = ex
                .span
                .evaluate(
                    omega,
                    eiv,
                    &ex.xs,
                    &ex.pairs[..n],
                    &mut shapes,
                    &mut clamped[..n],
                )
                .ok_or(Error::Singular {
                    what: "exact span (a resonance of the span clamped at both faces)",
                    omega,
                })?;
            for a in 0..4 {
                for e in 0..4 {
                    kc[a][e] += d[a][e];
                }
            }
            for w in 0..POINTS {
                for a in 0..4 {
                    loads[w][a] += shapes[w][a];
                }
            }
            for (&(o, l), g) in ex.pairs[..n].iter().zip(&clamped) {
                gint[o][l] += g;
            }
        }
        let blk = |r0: usize, c0: usize| -> M2<C64> {
            [
                [kc[r0][c0], kc[r0][c0 + 1]],
                [kc[r0 + 1][c0], kc[r0 + 1][c0 + 1]],
            ]
        };
        Ok(FaceBlocks {
            kaa: blk(0, 0),
            kab: blk(0, 2),
            kba: blk(2, 0),
            kbb: blk(2, 2),
            loads,
            gint,
        })
    }
}

/// The power flow `(ω/2) Im(xᴴ p)` of the wave `μ = m` (up to the factor ω/2), `x` its
/// amplitude from the dispersion matrix `P/m + Q + R m` (`k = [P, Q, R, K_aa, K_ab]`), `p` the
/// face force `(K_aa + K_ab m) x`.
#[inline(always)]
fn power_flow(k: &[M2<C64>; 5], m: C64) -> f64 {
    let [p, q, r, kaa, kab] = k;
    let inv_m = C64::new(1.0, 0.0) / m;
    let mut mm = [[C64::new(0.0, 0.0); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            mm[i][j] = p[i][j] * inv_m + q[i][j] + r[i][j] * m;
        }
    }
    let x = if cabs1(mm[0][0]) + cabs1(mm[0][1]) >= cabs1(mm[1][0]) + cabs1(mm[1][1]) {
        [-mm[0][1], mm[0][0]]
    } else {
        [mm[1][1], -mm[1][0]]
    };
    let f = mv2(
        &add2(
            kaa,
            &[
                [kab[0][0] * m, kab[0][1] * m],
                [kab[1][0] * m, kab[1][1] * m],
            ],
        ),
        x,
    );
    (x[0].conj() * f[0] + x[1].conj() * f[1]).im
}

/// `W₂ W₁⁻¹` from the pair of columns of `w` whose top 2×2 block is the best conditioned
/// (largest |det| against the columns' norms): the stiffness of the subspace `w` spans.
#[inline(always)]
fn subspace(w: &[[C64; 4]; 4]) -> Option<M2<C64>> {
    let mut norm = [0.0f64; 4];
    for (j, n) in norm.iter_mut().enumerate() {
        *n = (w[0][j].norm_sqr() + w[1][j].norm_sqr() + w[2][j].norm_sqr() + w[3][j].norm_sqr())
            .sqrt();
    }
    let mut best = (0usize, 1usize, -1.0);
    for j in 0..4 {
        for k in (j + 1)..4 {
            let det = w[0][j] * w[1][k] - w[0][k] * w[1][j];
            let sc = norm[j] * norm[k];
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
}

/// `T^e v` by the binary powers `pow[k] = T^(2^k)`.
#[inline(always)]
fn apply_power(pow: &[M2<C64>; MAX_POW], mut v: [C64; 2], mut e: i64) -> [C64; 2] {
    let mut k = 0;
    while e > 0 {
        if e & 1 == 1 {
            v = mv2(&pow[k], v);
        }
        e >>= 1;
        k += 1;
    }
    v
}
