//! Wave propagation in an infinite periodic chain of identical cells: the symplectic method of
//! the paper's Section 4.1 (eqs 10–16), for *any* cell. Nothing here knows about rails.
//!
//! # The cell (eqs 10, 16)
//! A cell has real symmetric stiffness `K` and mass `M` and its dofs are split into a left
//! interface `a` (n dofs), a right interface `b` (n dofs, matching `a` of the next cell) and
//! interior dofs `i`. With hysteretic damping of loss angle ν the harmonic (e^{iωt}) equations are
//! ```text
//!   D(ω) u = p,     D(ω) = e^{iν} K − ω² M                                    (eq. 16 × e^{iν})
//! ```
//! # Condensation and transfer matrix (eq. 12)
//! ```text
//!   K_aa = D_aa − D_ai D_ii⁻¹ D_ia,  K_ab = D_ab − D_ai D_ii⁻¹ D_ib,  K_bb likewise,  K_ba = K_abᵀ
//!   S = [ −K_ab⁻¹K_aa              K_ab⁻¹      ]      (u, p)_{k+1} = S (u, p)_k
//!       [ −K_ba + K_bb K_ab⁻¹K_aa  −K_bb K_ab⁻¹ ]
//! ```
//! where `p_k` is the force that the chain left of interface `k` exerts on the cell to its right.
//! `S` is symplectic, `SᵀJS = J` with `J = [[0, I], [−I, 0]]`, so its eigenvalues come in pairs
//! μ, 1/μ.
//!
//! # Wave basis (eqs 11, 13)
//! The `n` eigenvalues μ with |μ| < 1 are the waves that decay to the right; their eigenvectors
//! give `X_a` (displacement part) and `N_a` (force part). Their partners 1/μ give `X_b`, `N_b`.
//! With ν = 0 propagating waves have |μ| = 1; then the right-going member of each pair is the one
//! whose time-averaged power flow `(ω/2) Im(xᴴ n)` is positive (which is also the member that
//! gets |μ| < 1 as soon as ν > 0).
//!
//! The dynamic stiffnesses of the semi-infinite chains (eq. 11b) are
//! ```text
//!   P_a = N_a X_a⁻¹   (chain to the right of an interface, seen from its left end)
//!   P_b = −N_b X_b⁻¹  (chain to the left, seen from its right end)
//! ```
//! They depend only on the invariant subspaces, not on the eigenvectors: this module computes
//! them from an orthonormal basis of each subspace (the range of `∏(S − λ_j I)` over the other
//! group), which stays accurate where μ1 ≈ μ2 makes `X_a` ill-conditioned (the paper's Fig. 4).
//!
//! # Loaded cell and propagation (eqs 14, 15)
//! A load in one cell sees the rest of the chain as `P_b` on its face `a` and `P_a` on its face
//! `b`; its condensed equations are (eq. 14 with `u_a = X_b b`, `u_b = X_a a`)
//! ```text
//!   [ K_aa + P_b   K_ab     ] [u_a]   [p*_a]       p*_a = p_ae − D_ai D_ii⁻¹ p_ie
//!   [ K_ba       K_bb + P_a ] [u_b] = [p*_b]       p*_b = p_be − D_bi D_ii⁻¹ p_ie
//! ```
//! and interface displacements further away follow from eq. 15 in physical form,
//! `u_{k+1} = T_a u_k` to the right and `u_{k−1} = T_b u_k` to the left, with
//! `T_a = −(K_bb + P_a)⁻¹ K_ba = X_a μ X_a⁻¹` and `T_b = −(K_aa + P_b)⁻¹ K_ab = X_b μ X_b⁻¹`.
//!
//! Interfaces are numbered globally: interface `k` is the left face of cell `k`.
//!
//! # References
//! F. Lu, D. Kennedy, F.W. Williams, J.H. Lin, J. Sound Vib. 317 (2008) 236–249, Section 4.1;
//! W.X. Zhong, F.W. Williams, Proc. IMechE C 206 (1992) 371–379.

use crate::error::{loss_angle, Error, Result};
use crate::linalg::{all_finite, dotu, eye, fro, inv};
use crate::scalar::{re, to_f64, Field};
use ndarray::{concatenate, s, Array1, Array2, ArrayView1, Axis};
use ndarray_linalg::{Eig, SVD};

/// The split of a cell's dofs into left interface, right interface and interior (indices into the
/// cell's `K` and `M`). `left[j]` and `right[j]` must be the same physical dof on the two faces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Partition {
    /// Left-interface dofs `a`.
    pub left: Vec<usize>,
    /// Right-interface dofs `b`, in the same order as `left`.
    pub right: Vec<usize>,
    /// Interior dofs `i`.
    pub interior: Vec<usize>,
}

/// One cell of a periodic chain: `K`, `M`, loss angle ν and the partition of its dofs.
///
/// Validated at construction; every later computation is per frequency.
#[derive(Debug, Clone)]
pub struct PeriodicCell<A: Field> {
    n: usize,
    ni: usize,
    dofs: usize,
    /// `perm[new] = old`: the order [a, b, i].
    perm: Vec<usize>,
    /// `inv_perm[old] = new`.
    inv_perm: Vec<usize>,
    /// `e^{iν} K` in the order [a, b, i].
    ek: Array2<A>,
    /// `M` in the order [a, b, i].
    mp: Array2<A>,
    nu: f64,
}

impl<A: Field> PeriodicCell<A> {
    /// A cell from its stiffness `k`, mass `m` (both real symmetric, in SI units consistent
    /// with each other), hysteretic loss angle `nu` (rad, in [0, π/2)) and dof partition.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for non-square, mismatched or non-symmetric matrices, non-finite
    /// entries, or a partition that does not cover each dof exactly once or has `left` and
    /// `right` of different sizes or empty; [`Error::InvalidParameter`] for ν outside [0, π/2).
    ///
    /// # Example
    /// ```
    /// use ndarray::array;
    /// use railvib::periodic::{Partition, PeriodicCell};
    /// use railvib::c64;
    /// // a mass–spring chain: two masses per cell, springs between them
    /// let (k, m) = (1.0e6, 10.0);
    /// let kk = array![[k, -k, 0.0], [-k, 2.0 * k, -k], [0.0, -k, k]];
    /// let mm = array![[m / 2.0, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m / 2.0]];
    /// let part = Partition { left: vec![0], right: vec![2], interior: vec![1] };
    /// let cell = PeriodicCell::<c64>::new(kk, mm, 0.05, part).unwrap();
    /// let waves = cell.waves(100.0).unwrap();
    /// assert!(waves.mu()[0].norm() < 1.0);
    /// ```
    pub fn new(
        k: Array2<A::Real>,
        m: Array2<A::Real>,
        nu: A::Real,
        partition: Partition,
    ) -> Result<Self> {
        let nu = loss_angle("nu", to_f64::<A>(nu))?;
        let dofs = k.nrows();
        if k.ncols() != dofs || m.nrows() != dofs || m.ncols() != dofs {
            return Err(Error::InvalidInput {
                name: "K, M",
                reason: format!(
                    "K is {}x{} and M is {}x{}: both must be square and of the same size",
                    k.nrows(),
                    k.ncols(),
                    m.nrows(),
                    m.ncols()
                ),
            });
        }
        for (name, mat) in [("K", &k), ("M", &m)] {
            let scale = mat
                .iter()
                .map(|&x| to_f64::<A>(x).abs())
                .fold(0.0_f64, f64::max);
            for r in 0..dofs {
                for c in 0..dofs {
                    let (x, y) = (to_f64::<A>(mat[[r, c]]), to_f64::<A>(mat[[c, r]]));
                    if !x.is_finite() {
                        return Err(Error::InvalidInput {
                            name,
                            reason: format!("entry ({r}, {c}) is {x}"),
                        });
                    }
                    if (x - y).abs() > 1e-5 * scale {
                        return Err(Error::InvalidInput {
                            name,
                            reason: format!("not symmetric: ({r},{c}) = {x} but ({c},{r}) = {y}"),
                        });
                    }
                }
            }
        }
        let n = partition.left.len();
        if n == 0 || partition.right.len() != n {
            return Err(Error::InvalidInput {
                name: "partition",
                reason: format!(
                    "left has {} dofs and right has {}: both must be equal and non-zero",
                    n,
                    partition.right.len()
                ),
            });
        }
        let perm: Vec<usize> = partition
            .left
            .iter()
            .chain(&partition.right)
            .chain(&partition.interior)
            .copied()
            .collect();
        let mut seen = vec![false; dofs];
        for &d in &perm {
            if d >= dofs || seen[d] {
                return Err(Error::InvalidInput {
                    name: "partition",
                    reason: format!("dof {d} is out of range (0..{dofs}) or listed twice"),
                });
            }
            seen[d] = true;
        }
        if perm.len() != dofs {
            return Err(Error::InvalidInput {
                name: "partition",
                reason: format!("covers {} of the {dofs} dofs", perm.len()),
            });
        }
        let mut inv_perm = vec![0; dofs];
        for (new, &old) in perm.iter().enumerate() {
            inv_perm[old] = new;
        }
        let eiv = A::complex(nu.cos(), nu.sin());
        let ek = Array2::from_shape_fn((dofs, dofs), |(r, c)| eiv.mul_real(k[[perm[r], perm[c]]]));
        let mp = Array2::from_shape_fn((dofs, dofs), |(r, c)| A::from_real(m[[perm[r], perm[c]]]));
        Ok(Self {
            n,
            ni: dofs - 2 * n,
            dofs,
            perm,
            inv_perm,
            ek,
            mp,
            nu,
        })
    }

    /// Number of dofs on each interface, `n`.
    pub fn interface_dofs(&self) -> usize {
        self.n
    }

    /// Total number of dofs of the cell.
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// The loss angle ν in rad.
    pub fn loss_angle(&self) -> f64 {
        self.nu
    }

    /// Permutation: `perm()[j]` is the original dof at position `j` of the order [a, b, i].
    pub fn perm(&self) -> &[usize] {
        &self.perm
    }

    /// `e^{iν}K` in the order [a, b, i].
    pub fn damped_stiffness(&self) -> &Array2<A> {
        &self.ek
    }

    /// `M` (as complex) in the order [a, b, i].
    pub fn mass(&self) -> &Array2<A> {
        &self.mp
    }

    /// `D(ω) = e^{iν}K − ω²M` in the order [a, b, i] (eq. 16).
    pub fn dynamic_stiffness(&self, omega: A::Real) -> Array2<A> {
        let w2 = omega * omega;
        let mut d = self.ek.clone();
        d.zip_mut_with(&self.mp, |x, &m| *x -= m.mul_real(w2));
        d
    }

    /// Condenses the interior dofs at angular frequency `omega` (rad/s, ≥ 0) (eq. 12).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `omega`; [`Error::Singular`]
    /// when the interior is at a resonance with both faces clamped.
    pub fn condense(&self, omega: A::Real) -> Result<Condensed<A>> {
        let w = to_f64::<A>(omega);
        crate::error::non_negative("omega", w)?;
        let d = self.dynamic_stiffness(omega);
        let nf = 2 * self.n;
        let dff = d.slice(s![..nf, ..nf]).to_owned();
        let dfi = d.slice(s![..nf, nf..]).to_owned();
        let dii = d.slice(s![nf.., nf..]).to_owned();
        let dii_inv = inv(&dii, "interior dynamic stiffness D_ii", w)?;
        let kff = if self.ni > 0 {
            &dff - &dfi.dot(&dii_inv).dot(&dfi.t())
        } else {
            dff
        };
        if !all_finite(&kff) {
            return Err(Error::NonFinite {
                what: "condensed dynamic stiffness",
                omega: w,
            });
        }
        Ok(Condensed {
            omega: w,
            n: self.n,
            kff,
            dfi,
            dii_inv,
        })
    }

    /// The transfer matrix `S(ω)` (eq. 12), in the state `(u, p)` of an interface.
    ///
    /// # Errors
    /// As [`condense`](Self::condense), and [`Error::Singular`] when `K_ab` is singular.
    pub fn transfer_matrix(&self, omega: A::Real) -> Result<Array2<A>> {
        self.condense(omega)?.transfer_matrix()
    }

    /// The wave basis at `omega` (eqs 11, 13): see [`Waves`].
    ///
    /// # Errors
    /// As [`transfer_matrix`](Self::transfer_matrix), plus LAPACK failures and
    /// [`Error::Singular`] when the waves cannot be split (an undamped cut-off frequency, where
    /// μ = 1/μ = ±1).
    pub fn waves(&self, omega: A::Real) -> Result<Waves<A>> {
        let cond = self.condense(omega)?;
        Waves::from_condensed(cond)
    }

    /// Solves the infinite chain at `omega`: waves, semi-infinite stiffnesses and the loaded
    /// cell, ready for receptances between any points (see [`InfiniteChain`]).
    ///
    /// # Errors
    /// As [`waves`](Self::waves), and [`Error::Singular`] at a resonance of the infinite chain.
    pub fn solve(&self, omega: A::Real) -> Result<InfiniteChain<A>> {
        InfiniteChain::new(self.waves(omega)?)
    }

    /// Prepares a point of the chain: `shape` is a load (and observation) distribution over the
    /// cell's dofs in their *original* order (for a beam, its shape functions at the point), and
    /// `cell` is the index of the cell the point lies in.
    ///
    /// # Panics
    /// If `shape.len()` is not the number of dofs of the cell.
    pub fn point(&self, cell: i64, shape: ArrayView1<A::Real>) -> ChainPoint<A> {
        assert_eq!(shape.len(), self.dofs, "shape vector has the wrong length");
        let permuted = Array1::from_shape_fn(self.dofs, |j| shape[self.perm[j]]);
        ChainPoint {
            cell,
            shape: permuted,
        }
    }

    /// Maps a vector in the order [a, b, i] back to the original dof order.
    pub fn unpermute(&self, v: &Array1<A>) -> Array1<A> {
        Array1::from_shape_fn(self.dofs, |old| v[self.inv_perm[old]])
    }
}

/// A point of the chain: its cell index and its load distribution over the cell's dofs (stored in
/// the order [a, b, i]). Made by [`PeriodicCell::point`].
#[derive(Debug, Clone)]
pub struct ChainPoint<A: Field> {
    /// Index of the cell.
    pub cell: i64,
    shape: Array1<A::Real>,
}

/// The condensed cell at one frequency (eq. 12).
#[derive(Debug, Clone)]
pub struct Condensed<A: Field> {
    omega: f64,
    n: usize,
    /// `[[K_aa, K_ab], [K_ba, K_bb]]`, `2n × 2n`.
    kff: Array2<A>,
    dfi: Array2<A>,
    dii_inv: Array2<A>,
}

impl<A: Field> Condensed<A> {
    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// `K_aa`.
    pub fn kaa(&self) -> Array2<A> {
        self.kff.slice(s![..self.n, ..self.n]).to_owned()
    }
    /// `K_ab`.
    pub fn kab(&self) -> Array2<A> {
        self.kff.slice(s![..self.n, self.n..]).to_owned()
    }
    /// `K_ba`.
    pub fn kba(&self) -> Array2<A> {
        self.kff.slice(s![self.n.., ..self.n]).to_owned()
    }
    /// `K_bb`.
    pub fn kbb(&self) -> Array2<A> {
        self.kff.slice(s![self.n.., self.n..]).to_owned()
    }
    /// The whole condensed matrix `[[K_aa, K_ab], [K_ba, K_bb]]`.
    pub fn faces(&self) -> &Array2<A> {
        &self.kff
    }

    /// The transfer matrix `S` (eq. 12).
    ///
    /// # Errors
    /// [`Error::Singular`] when `K_ab` is singular.
    pub fn transfer_matrix(&self) -> Result<Array2<A>> {
        let (kaa, kab, kba, kbb) = (self.kaa(), self.kab(), self.kba(), self.kbb());
        let kab_inv = inv(&kab, "K_ab", self.omega)?;
        let saa = -kab_inv.dot(&kaa);
        let sba = -(kba + kbb.dot(&saa));
        let sbb = -kbb.dot(&kab_inv);
        let top = concatenate![Axis(1), saa, kab_inv];
        let bot = concatenate![Axis(1), sba, sbb];
        Ok(concatenate![Axis(0), top, bot])
    }

    /// Condensed load vector `p* = p_f − D_fi D_ii⁻¹ p_i` of a point (eq. 14), and the interior
    /// response `D_ii⁻¹ p_i` to the same load with both faces clamped.
    fn condensed_load(&self, shape: &Array1<A::Real>) -> (Array1<A>, Array1<A>) {
        let nf = 2 * self.n;
        let v = shape.mapv(A::from_real);
        let vf = v.slice(s![..nf]).to_owned();
        if self.dii_inv.nrows() == 0 {
            return (vf, Array1::zeros(0));
        }
        let vi = v.slice(s![nf..]);
        let y = self.dii_inv.dot(&vi);
        (vf - self.dfi.dot(&y), y)
    }
}

/// The wave basis of a cell at one frequency (eqs 11, 13).
#[derive(Debug, Clone)]
pub struct Waves<A: Field> {
    cond: Condensed<A>,
    s: Array2<A>,
    s_scaled: Array2<A>,
    kappa: f64,
    mu: Array1<A>,
    mu_left: Array1<A>,
    xa: Array2<A>,
    na: Array2<A>,
    xb: Array2<A>,
    nb: Array2<A>,
    pa: Array2<A>,
    pb: Array2<A>,
}

impl<A: Field> Waves<A> {
    /// Computes the waves from a condensed cell.
    ///
    /// # Errors
    /// As [`PeriodicCell::waves`].
    pub fn from_condensed(cond: Condensed<A>) -> Result<Self> {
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
        // Classify: modulus first, power flow on the unit circle.
        let tau = crate::scalar::eps::<A>().sqrt();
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
        if mu.iter().any(|z| to_f64::<A>(z.abs()) > 1.0 + 10.0 * tau) {
            return Err(Error::Singular {
                what: "wave split (transfer matrix S too ill-conditioned: a right-going |mu| > 1)",
                omega,
            });
        }
        // Semi-infinite stiffnesses from orthonormal bases of the invariant subspaces.
        let pa = subspace_stiffness(&ss, &mu_left, n, omega)?.mapv(|z| z.mul_real(kap));
        let pb = -subspace_stiffness(&ss, &mu, n, omega)?.mapv(|z| z.mul_real(kap));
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

/// For the invariant subspace of `S` complementary to the eigenvalues `other` (n of them),
/// returns `Q₂ Q₁⁻¹` where `[Q₁; Q₂]` is an orthonormal basis of that subspace: the range of
/// `∏_j (S − other_j I)`.
fn subspace_stiffness<A: Field>(
    s: &Array2<A>,
    other: &Array1<A>,
    n: usize,
    omega: f64,
) -> Result<Array2<A>> {
    let id = eye::<A>(2 * n);
    let mut w = id.clone();
    for &l in other.iter() {
        w = w.dot(&(s - &id.mapv(|z| z * l)));
        // keep the product O(1)
        let nw = fro(w.view());
        if nw > 0.0 && nw.is_finite() {
            w.mapv_inplace(|z| z.div_real(re::<A>(nw)));
        }
    }
    let (u, _, _) = w.svd(true, false)?;
    let u = u.expect("U was requested");
    let q1 = u.slice(s![..n, ..n]).to_owned();
    let q2 = u.slice(s![n.., ..n]).to_owned();
    let q1i = inv(&q1, "wave basis X (no semi-infinite stiffness)", omega)?;
    Ok(q2.dot(&q1i))
}

/// The infinite chain solved at one frequency: loaded-cell matrix (eq. 14) and the interface
/// propagators `T_a`, `T_b` (eq. 15). Made by [`PeriodicCell::solve`].
#[derive(Debug, Clone)]
pub struct InfiniteChain<A: Field> {
    waves: Waves<A>,
    z_inv: Array2<A>,
    ta: Array2<A>,
    tb: Array2<A>,
}

/// A load prepared at one frequency: its cell, condensed load vector and clamped-interior response.
#[derive(Debug, Clone)]
pub struct PreparedPoint<A: Field> {
    cell: i64,
    /// Condensed load vector `p*` (2n), order [a, b].
    load: Array1<A>,
    /// Interior response with clamped faces, `D_ii⁻¹ p_i`.
    interior: Array1<A>,
    /// The interior part of the shape (for observation).
    shape_i: Array1<A>,
}

impl<A: Field> PreparedPoint<A> {
    /// Index of the cell of the point.
    pub fn cell(&self) -> i64 {
        self.cell
    }
    /// The condensed load vector `p*` (eq. 14), faces [a, b].
    pub fn load(&self) -> &Array1<A> {
        &self.load
    }
}

impl<A: Field> InfiniteChain<A> {
    fn new(waves: Waves<A>) -> Result<Self> {
        let n = waves.cond.n;
        let omega = waves.omega();
        let mut z = waves.cond.kff.clone();
        {
            let mut zaa = z.slice_mut(s![..n, ..n]);
            zaa += &waves.pb;
        }
        {
            let mut zbb = z.slice_mut(s![n.., n..]);
            zbb += &waves.pa;
        }
        let z_inv = inv(&z, "loaded-cell stiffness (eq. 14)", omega)?;
        let kbb_pa = waves.cond.kbb() + &waves.pa;
        let kaa_pb = waves.cond.kaa() + &waves.pb;
        let ta = -inv(&kbb_pa, "K_bb + P_a", omega)?.dot(&waves.cond.kba());
        let tb = -inv(&kaa_pb, "K_aa + P_b", omega)?.dot(&waves.cond.kab());
        Ok(Self {
            waves,
            z_inv,
            ta,
            tb,
        })
    }

    /// The waves at this frequency.
    pub fn waves(&self) -> &Waves<A> {
        &self.waves
    }
    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.waves.omega()
    }
    /// `T_a = −(K_bb + P_a)⁻¹ K_ba`: `u_{k+1} = T_a u_k` right of a load.
    pub fn ta(&self) -> &Array2<A> {
        &self.ta
    }
    /// `T_b = −(K_aa + P_b)⁻¹ K_ab`: `u_{k−1} = T_b u_k` left of a load.
    pub fn tb(&self) -> &Array2<A> {
        &self.tb
    }

    /// Prepares a point for use as load or observation at this frequency.
    pub fn prepare(&self, p: &ChainPoint<A>) -> PreparedPoint<A> {
        let (load, interior) = self.waves.cond.condensed_load(&p.shape);
        let nf = 2 * self.waves.cond.n;
        PreparedPoint {
            cell: p.cell,
            load,
            interior,
            shape_i: p.shape.slice(s![nf..]).mapv(A::from_real),
        }
    }

    /// The part of the same-cell receptance that the faces do not carry: `obs_iᵀ D_ii⁻¹ load_i`,
    /// the interior response with both faces clamped (zero when the load has no interior part,
    /// as for the paper's one-element rail). Zero for points in different cells.
    pub fn clamped_interior_receptance(
        &self,
        obs: &PreparedPoint<A>,
        load: &PreparedPoint<A>,
    ) -> A {
        if obs.cell == load.cell {
            dotu(obs.shape_i.view(), load.interior.view())
        } else {
            A::zero()
        }
    }

    /// Face displacements `[u_a; u_b]` of the loaded cell under a unit load at `p` (eq. 14).
    pub fn loaded_faces(&self, p: &PreparedPoint<A>) -> Array1<A> {
        self.z_inv.dot(&p.load)
    }

    /// Displacement of interface `k` (the left face of cell `k`) under a unit load at `p`
    /// (eq. 15).
    pub fn interface_displacement(&self, p: &PreparedPoint<A>, k: i64) -> Array1<A> {
        let q = self.loaded_faces(p);
        self.interface_from_faces(&q, p.cell, k)
    }

    fn interface_from_faces(&self, q: &Array1<A>, cell: i64, k: i64) -> Array1<A> {
        let n = self.waves.cond.n;
        if k > cell {
            let mut u = q.slice(s![n..]).to_owned();
            for _ in 0..(k - cell - 1) {
                u = self.ta.dot(&u);
            }
            u
        } else {
            let mut u = q.slice(s![..n]).to_owned();
            for _ in 0..(cell - k) {
                u = self.tb.dot(&u);
            }
            u
        }
    }

    /// Receptance: the response measured by `obs` to a unit load at `load` (both prepared at
    /// this frequency). For beam shape functions this is the displacement at one point due to a
    /// unit force at another. By reciprocity it is symmetric in its two arguments.
    pub fn receptance(&self, obs: &PreparedPoint<A>, load: &PreparedPoint<A>) -> A {
        let n = self.waves.cond.n;
        let q = self.loaded_faces(load);
        if obs.cell == load.cell {
            return dotu(obs.load.view(), q.view())
                + dotu(obs.shape_i.view(), load.interior.view());
        }
        let ul = self.interface_from_faces(&q, load.cell, obs.cell);
        let ur = self.interface_from_faces(&q, load.cell, obs.cell + 1);
        dotu(obs.load.slice(s![..n]), ul.view()) + dotu(obs.load.slice(s![n..]), ur.view())
    }

    /// The receptance matrix between a set of prepared points, `G[i][j] = receptance(i, j)`.
    pub fn receptance_matrix(&self, pts: &[PreparedPoint<A>]) -> Array2<A> {
        let m = pts.len();
        Array2::from_shape_fn((m, m), |(i, j)| self.receptance(&pts[i], &pts[j]))
    }

    /// Full dof response of the cell `obs_cell` to a unit load at `load`, in the order
    /// [a, b, i] (map it back with [`PeriodicCell::unpermute`]).
    pub fn cell_response(&self, obs_cell: i64, load: &PreparedPoint<A>) -> Array1<A> {
        let q = self.loaded_faces(load);
        let faces = if obs_cell == load.cell {
            q.clone()
        } else {
            let ul = self.interface_from_faces(&q, load.cell, obs_cell);
            let ur = self.interface_from_faces(&q, load.cell, obs_cell + 1);
            concatenate![Axis(0), ul, ur]
        };
        let c = &self.waves.cond;
        let mut interior = -c.dii_inv.dot(&c.dfi.t().dot(&faces));
        if obs_cell == load.cell {
            interior += &load.interior;
        }
        concatenate![Axis(0), faces, interior]
    }
}

/// A finite chain of `cells` identical cells with both end interfaces clamped, assembled directly
/// (no waves) and solved as a band matrix. The independent oracle for [`InfiniteChain`]: away
/// from the ends and with damping, its receptances tend to the infinite chain's as the chain
/// grows; it is also the paper's FEM verification model when the cell is a track cell.
///
/// Cells are numbered `first_cell .. first_cell + cells`; global dofs are ordered cell by cell as
/// [interface c, interior c], then the last interface, with the two end interfaces removed.
#[derive(Debug, Clone)]
pub struct FiniteChain<A: Field> {
    cell: PeriodicCell<A>,
    first: i64,
    cells: usize,
}

/// A finite chain factorised at one frequency.
#[derive(Debug, Clone)]
pub struct FiniteChainSolution<A: Field> {
    chain: FiniteChain<A>,
    lu: crate::banded::BandLu<A>,
    omega: f64,
}

impl<A: Field> FiniteChain<A> {
    /// A chain of `cells` ≥ 1 cells, the first of which has index `first_cell`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when `cells` is zero.
    pub fn new(cell: PeriodicCell<A>, first_cell: i64, cells: usize) -> Result<Self> {
        if cells == 0 {
            return Err(Error::InvalidParameter {
                name: "cells",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        Ok(Self {
            cell,
            first: first_cell,
            cells,
        })
    }

    /// Number of unknowns after clamping the ends.
    pub fn unknowns(&self) -> usize {
        let (n, ni) = (self.cell.n, self.cell.ni);
        self.cells * (n + ni) + n - 2 * n
    }

    /// Global unknown of local dof `j` (order [a, b, i]) of cell `c` (0-based), or `None` if
    /// it is clamped.
    fn global(&self, c: usize, j: usize) -> Option<usize> {
        let (n, ni) = (self.cell.n, self.cell.ni);
        let stride = n + ni;
        // position in the unclamped numbering
        let g = if j < n {
            c * stride + j
        } else if j < 2 * n {
            (c + 1) * stride + (j - n)
        } else {
            c * stride + n + (j - 2 * n)
        };
        let total = self.cells * stride + n;
        if g < n || g >= total - n {
            None
        } else {
            Some(g - n)
        }
    }

    /// Assembles and factorises the chain at `omega` (rad/s).
    ///
    /// # Errors
    /// [`Error::Singular`] at a resonance of the clamped chain.
    pub fn solve(&self, omega: A::Real) -> Result<FiniteChainSolution<A>> {
        let w = to_f64::<A>(omega);
        crate::error::non_negative("omega", w)?;
        let d = self.cell.dynamic_stiffness(omega);
        let nd = self.cell.dofs;
        let bw = nd - 1;
        let mut band = crate::banded::BandMatrix::zeros(self.unknowns(), bw, bw);
        for c in 0..self.cells {
            for r in 0..nd {
                let Some(gr) = self.global(c, r) else {
                    continue;
                };
                for s in 0..nd {
                    if let Some(gs) = self.global(c, s) {
                        band.add(gr, gs, d[[r, s]]);
                    }
                }
            }
        }
        Ok(FiniteChainSolution {
            chain: self.clone(),
            lu: band.factorize(w)?,
            omega: w,
        })
    }
}

impl<A: Field> FiniteChainSolution<A> {
    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    fn local(&self, p: &ChainPoint<A>) -> Result<usize> {
        let c = p.cell - self.chain.first;
        if c < 0 || c >= self.chain.cells as i64 {
            return Err(Error::InvalidInput {
                name: "point",
                reason: format!(
                    "cell {} is outside the finite chain {}..{}",
                    p.cell,
                    self.chain.first,
                    self.chain.first + self.chain.cells as i64
                ),
            });
        }
        Ok(c as usize)
    }

    /// Displacements of all unknowns under a unit load at `p`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `p` is outside the chain.
    pub fn response(&self, p: &ChainPoint<A>) -> Result<Vec<A>> {
        let c = self.local(p)?;
        let mut b = vec![A::zero(); self.chain.unknowns()];
        for (j, &v) in p.shape.iter().enumerate() {
            if let Some(g) = self.chain.global(c, j) {
                b[g] += A::from_real(v);
            }
        }
        self.lu.solve_inplace(&mut b);
        Ok(b)
    }

    /// Observes a response vector (from [`response`](Self::response)) at point `p`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `p` is outside the chain.
    pub fn observe(&self, u: &[A], p: &ChainPoint<A>) -> Result<A> {
        let c = self.local(p)?;
        Ok(p.shape
            .iter()
            .enumerate()
            .filter_map(|(j, &v)| self.chain.global(c, j).map(|g| u[g].mul_real(v)))
            .fold(A::zero(), |a, b| a + b))
    }

    /// Receptance: response at `obs` to a unit load at `load`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when a point is outside the chain.
    pub fn receptance(&self, obs: &ChainPoint<A>, load: &ChainPoint<A>) -> Result<A> {
        let u = self.response(load)?;
        self.observe(&u, obs)
    }
}
