//! The periodic cell and its dof partition (eqs 10, 16), and points of the chain.

use super::*;
use crate::error::{loss_angle, Error, Result};
use crate::linalg::{all_finite, inv};
use crate::scalar::{c64, to_f64, Field};
use ndarray::{s, Array1, Array2, ArrayView1};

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
    pub(super) n: usize,
    pub(super) ni: usize,
    pub(super) dofs: usize,
    /// `perm[new] = old`: the order [a, b, i].
    pub(super) perm: Vec<usize>,
    /// `inv_perm[old] = new`.
    pub(super) inv_perm: Vec<usize>,
    /// `e^{iν} K` in the order [a, b, i].
    pub(super) ek: Array2<A>,
    /// `M` in the order [a, b, i].
    pub(super) mp: Array2<A>,
    /// `K` (real, as complex) in the order [a, b, i].
    pub(super) kp: Array2<A>,
    pub(super) nu: f64,
    pub(super) damping: CellDamping,
    /// A frequency-dependent element between the faces, if any.
    pub(super) exact: Option<std::sync::Arc<dyn ExactSpan>>,
    /// `K` and `M` in double precision in the order [a, b, i], where the cell was made from
    /// double-precision data ([`with_double_data`](Self::with_double_data)): what the
    /// single-precision route ([`single`](super::single)) condenses.
    pub(super) double: Option<std::sync::Arc<(Array2<f64>, Array2<f64>)>>,
}

/// A frequency-dependent element between a cell's two faces (a two-dof interface each), added
/// to `D(ω)`: for a rail span, its exact dynamic stiffness. It also gives the response and
/// load at a point inside it: the dynamic shape functions and the response with both faces
/// clamped. `eta` is the damping factor on its stiffness at that frequency. Values are `None`
/// where they do not exist (a resonance of the element clamped at both faces).
pub trait ExactSpan: std::fmt::Debug + Send + Sync {
    /// `f = D q` between the face dofs `q = (a₁, a₂, b₁, b₂)`.
    fn stiffness(&self, omega: f64, eta: c64) -> Option<[[c64; 4]; 4]>;
    /// The field at `x` under face displacements `q`: `N(x)ᵀ q`.
    fn shape(&self, x: f64, omega: f64, eta: c64) -> Option<[c64; 4]>;
    /// The response at `x` to a unit load at `xi`, both faces clamped.
    fn clamped(&self, x: f64, xi: f64, omega: f64, eta: c64) -> Option<c64>;
    /// Everything a solver needs at one frequency, at once: returns `D` and writes the shape
    /// functions at the points `xs` into `shapes` and the clamped response at `xs[o]` to a
    /// unit load at `xs[l]` of each pair `(o, l)` of `pairs` into `clamped`. The default calls
    /// the three methods above; an implementation overrides it to share the work of one
    /// frequency between them (as [`crate::track::rail::ExactRailSpan`] does). `None` where
    /// any of them does not exist. The slices' lengths are the caller's to match.
    fn evaluate(
        &self,
        omega: f64,
        eta: c64,
        xs: &[f64],
        pairs: &[(usize, usize)],
        shapes: &mut [[c64; 4]],
        clamped: &mut [c64],
    ) -> Option<[[c64; 4]; 4]> {
        for (n, &x) in shapes.iter_mut().zip(xs) {
            *n = self.shape(x, omega, eta)?;
        }
        for (g, &(o, l)) in clamped.iter_mut().zip(pairs) {
            *g = self.clamped(xs[o], xs[l], omega, eta)?;
        }
        self.stiffness(omega, eta)
    }
}

/// How the loss angle ν damps a cell's stiffness `K`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CellDamping {
    /// Hysteretic: `e^{iν} K` at every frequency (eq. 16). Not causal: for the frequency domain.
    Hysteretic,
    /// Viscous: `K cos ν + iω (K sin ν / ω_ref)`, a spring `K cos ν` beside a dashpot
    /// `K sin ν / ω_ref`, equal to the hysteretic `e^{iν}K` at `ω = ω_ref` (rad/s). Causal: the
    /// model a time-domain simulation can run.
    Viscous {
        /// The reference angular frequency `ω_ref`, rad/s.
        reference_omega: f64,
    },
}

impl CellDamping {
    /// The factor on `K` at `omega` (rad/s) for the loss angle `nu`: `e^{iν}` or
    /// `cos ν + i (ω/ω_ref) sin ν`.
    pub fn factor(&self, nu: f64, omega: f64) -> (f64, f64) {
        match *self {
            CellDamping::Hysteretic => (nu.cos(), nu.sin()),
            CellDamping::Viscous { reference_omega } => {
                (nu.cos(), omega / reference_omega * nu.sin())
            }
        }
    }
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
        let kp = Array2::from_shape_fn((dofs, dofs), |(r, c)| A::from_real(k[[perm[r], perm[c]]]));
        Ok(Self {
            n,
            ni: dofs - 2 * n,
            dofs,
            perm,
            inv_perm,
            ek,
            mp,
            kp,
            nu,
            damping: CellDamping::Hysteretic,
            exact: None,
            double: None,
        })
    }

    /// The same cell keeping the double-precision `k` and `m` it was rounded from (original
    /// dof order): in single precision the condensation is done on them
    /// ([`single`](super::single)), so that the rounding of the data to `f32` does not enter
    /// it. (Rounding `K` to `f32` alone moves the condensed cell by `ε 12 EI / l_e³`, which on
    /// 13.5 mm elements over supports ×0.1 is 1.5 of the receptance.)
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `K, M` when their sizes are not the cell's.
    pub(crate) fn with_double_data(mut self, k: &Array2<f64>, m: &Array2<f64>) -> Result<Self> {
        let d = self.dofs;
        if k.dim() != (d, d) || m.dim() != (d, d) {
            return Err(Error::InvalidInput {
                name: "K, M",
                reason: format!("double-precision data of the wrong size for {d} dofs"),
            });
        }
        let p = &self.perm;
        let kp = Array2::from_shape_fn((d, d), |(r, c)| k[[p[r], p[c]]]);
        let mp = Array2::from_shape_fn((d, d), |(r, c)| m[[p[r], p[c]]]);
        self.double = Some(std::sync::Arc::new((kp, mp)));
        Ok(self)
    }

    /// The same cell with viscous instead of hysteretic damping, equal to it at the reference
    /// angular frequency `reference_omega` (rad/s, > 0): see [`CellDamping::Viscous`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `reference_omega` when it is not finite and > 0.
    pub fn with_viscous_damping(mut self, reference_omega: f64) -> Result<Self> {
        crate::error::positive("reference_omega", reference_omega)?;
        self.damping = CellDamping::Viscous { reference_omega };
        Ok(self)
    }

    /// The same cell with a frequency-dependent element between its faces added to `D(ω)`
    /// (its stiffness damped by the cell's own factor, `e^{iν}` or the viscous one).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `exact` unless the faces have two dofs each.
    pub fn with_exact_span(mut self, span: std::sync::Arc<dyn ExactSpan>) -> Result<Self> {
        if self.n != 2 {
            return Err(Error::InvalidInput {
                name: "exact",
                reason: format!(
                    "the faces have {} dofs each (an exact span joins two)",
                    self.n
                ),
            });
        }
        self.exact = Some(span);
        Ok(self)
    }

    /// The frequency-dependent element between the faces, if any.
    pub fn exact_span(&self) -> Option<&dyn ExactSpan> {
        self.exact.as_deref()
    }

    /// The damping factor on the stiffness at `omega`.
    pub(crate) fn eta(&self, omega: f64) -> c64 {
        let (a, b) = self.damping.factor(self.nu, omega);
        c64::new(a, b)
    }

    /// How ν damps the stiffness.
    pub fn damping(&self) -> CellDamping {
        self.damping
    }

    /// `K` (real, as complex) in the order [a, b, i].
    pub fn stiffness(&self) -> &Array2<A> {
        &self.kp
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

    /// `e^{iν}K` in the order [a, b, i] (the hysteretic damped stiffness; with viscous
    /// damping the stiffness is [`dynamic_stiffness`](Self::dynamic_stiffness)'s, per frequency).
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
        let mut d = match self.damping {
            CellDamping::Hysteretic => self.ek.clone(),
            CellDamping::Viscous { .. } => {
                let (a, b) = self.damping.factor(self.nu, to_f64::<A>(omega));
                let eta = A::complex(crate::scalar::re::<A>(a), crate::scalar::re::<A>(b));
                self.kp.mapv(|k| eta * k)
            }
        };
        d.zip_mut_with(&self.mp, |x, &m| *x -= m.mul_real(w2));
        if let Some(span) = &self.exact {
            let w = to_f64::<A>(omega);
            let ds = span.stiffness(w, self.eta(w));
            for r in 0..4 {
                for c in 0..4 {
                    let z = ds.map_or(c64::new(f64::NAN, f64::NAN), |m| m[r][c]);
                    d[[r, c]] +=
                        A::complex(crate::scalar::re::<A>(z.re), crate::scalar::re::<A>(z.im));
                }
            }
        }
        d
    }

    /// Condenses the interior dofs at angular frequency `omega` (rad/s, ≥ 0) (eq. 12).
    ///
    /// In single precision (`c32`) in double precision, from the cell's double-precision data
    /// where it keeps them, and rounded (see [`single`](super::single)).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `omega`; [`Error::Singular`]
    /// when the interior is at a resonance with both faces clamped.
    pub fn condense(&self, omega: A::Real) -> Result<Condensed<A>> {
        crate::error::non_negative("omega", to_f64::<A>(omega))?;
        self.condense_unchecked(omega)
    }

    /// [`condense`](Self::condense) for an `omega` the caller has validated.
    pub(crate) fn condense_unchecked(&self, omega: A::Real) -> Result<Condensed<A>> {
        let w = to_f64::<A>(omega);
        if crate::scalar::eps::<A>() > 1e-10 {
            // single precision: condensed in double precision and rounded (super::single)
            return super::single::condensed(self, w);
        }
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
    /// In single precision (`c32`) it is formed in double precision, from the cell's
    /// double-precision data where it keeps them, and rounded (see [`single`](super::single)).
    ///
    /// # Errors
    /// As [`condense`](Self::condense), and [`Error::Singular`] when `K_ab` is singular.
    pub fn transfer_matrix(&self, omega: A::Real) -> Result<Array2<A>> {
        if crate::scalar::eps::<A>() > 1e-10 {
            crate::error::non_negative("omega", to_f64::<A>(omega))?;
            let s =
                super::single::condensed_in_double(self, to_f64::<A>(omega))?.transfer_matrix()?;
            return Ok(super::single::demote(&s));
        }
        self.condense(omega)?.transfer_matrix()
    }

    /// The wave basis at `omega` (eqs 11, 13): see [`Waves`].
    ///
    /// In single precision (`c32`) the split is computed in double precision, from the cell's
    /// double-precision data where it keeps them, and rounded (see [`single`](super::single)).
    ///
    /// # Errors
    /// As [`transfer_matrix`](Self::transfer_matrix), plus LAPACK failures and
    /// [`Error::Singular`] when the waves cannot be split (an undamped cut-off frequency, where
    /// μ = 1/μ = ±1).
    pub fn waves(&self, omega: A::Real) -> Result<Waves<A>> {
        if crate::scalar::eps::<A>() > 1e-10 {
            crate::error::non_negative("omega", to_f64::<A>(omega))?;
            let cond64 = super::single::condensed_in_double(self, to_f64::<A>(omega))?;
            return super::single::waves_in_double(cond64);
        }
        let cond = self.condense(omega)?;
        Waves::from_condensed(cond)
    }

    /// Solves the infinite chain at `omega`: waves, semi-infinite stiffnesses and the loaded
    /// cell, ready for receptances between any points (see [`InfiniteChain`]).
    ///
    /// In single precision (`c32`) the condensation, the wave split, the semi-infinite
    /// stiffnesses (checked by Newton's method) and the loaded cell are computed in double
    /// precision and rounded: see [`single`](super::single).
    ///
    /// # Errors
    /// As [`waves`](Self::waves), and [`Error::Singular`] at a resonance of the infinite chain;
    /// in single precision [`Error::Precision`] where the check of [`single`](super::single)
    /// fails (the answer could be beyond single precision's tolerance).
    pub fn solve(&self, omega: A::Real) -> Result<InfiniteChain<A>> {
        crate::error::non_negative("omega", to_f64::<A>(omega))?;
        self.solve_unchecked(omega)
    }

    /// Solves the infinite chain at `omega` without the transfer matrix: the semi-infinite
    /// stiffnesses by cyclic reduction on the condensed blocks (see the `reduction` notes in
    /// this module's documentation), for cells whose `S` is ill-conditioned or cannot be formed
    /// (long cells, strongly evanescent waves). [`InfiniteChain::waves`] is then `None`.
    ///
    /// In single precision (`c32`) the condensation and the reduction are done in double
    /// precision (from the cell's double-precision data where it keeps them) and the chain
    /// rounded: wholly in `c32` a pattern's receptance was up to 14.1 off `c64` at the ±90 %
    /// corners; now at most 5.7e-5 ([`single`](super::single)).
    ///
    /// # Errors
    /// As [`condense`](Self::condense); [`Error::Singular`] when a wave lies on the unit circle
    /// (ν = 0 in a pass band: use [`solve`](Self::solve)) or at a resonance of the chain, and
    /// for every undamped cell with an exact span (ν = 0 and
    /// [`with_exact_span`](Self::with_exact_span)): there the reduction was measured to accept
    /// a wave within 1e-11 of the unit circle taken the wrong way (1.2 m spans at 1962 Hz:
    /// 143 % off the S path, both of its checks passed; five such frequencies in 5600 solves
    /// of undamped exact spans, none among finite elements), so it is not offered. Use
    /// [`solve`](Self::solve), or a loss angle above zero.
    pub fn solve_by_reduction(&self, omega: A::Real) -> Result<InfiniteChain<A>> {
        crate::error::non_negative("omega", to_f64::<A>(omega))?;
        if self.nu == 0.0 && self.exact.is_some() {
            return Err(Error::Singular {
                what: "cyclic reduction of an undamped exact-span cell (a wave near the unit circle may be taken the wrong way): use solve, or a loss angle above zero",
                omega: to_f64::<A>(omega),
            });
        }
        let w = to_f64::<A>(omega);
        if crate::scalar::eps::<A>() > 1e-10 {
            // single precision: the reduction in double precision (super::single)
            return super::single::solve_by_reduction(self, w);
        }
        let cond = self.condense_unchecked(omega)?;
        let (pa, pb) = super::reduction::semi_infinite(&cond, self.nu == 0.0)?;
        Ok(InfiniteChain::from_stiffnesses(cond, &pa, &pb, None)?
            .with_exact(self.exact.clone().map(|e| (e, self.eta(w)))))
    }

    /// [`solve`](Self::solve) for an `omega` the caller has validated (the sweeps' inner loop).
    pub(crate) fn solve_unchecked(&self, omega: A::Real) -> Result<InfiniteChain<A>> {
        let w = to_f64::<A>(omega);
        if crate::scalar::eps::<A>() > 1e-10 {
            // single precision: the ill-conditioned steps in double, checked (super::single)
            return super::single::solve(self, w);
        }
        Ok(
            InfiniteChain::new(Waves::from_condensed(self.condense_unchecked(omega)?)?)?
                .with_exact(self.exact.clone().map(|e| (e, self.eta(w)))),
        )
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
            exact_xi: None,
        }
    }

    /// A point at `xi` inside the cell's exact span (see [`with_exact_span`](Self::with_exact_span))
    /// of cell `cell`: its load and response come from the span's dynamic shape functions and
    /// its clamped response, per frequency.
    pub fn exact_point(&self, cell: i64, xi: f64) -> ChainPoint<A> {
        ChainPoint {
            cell,
            shape: Array1::zeros(self.dofs),
            exact_xi: Some(xi),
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
    pub(super) shape: Array1<A::Real>,
    /// The place inside the cell's exact span, for a point of [`PeriodicCell::exact_point`].
    pub(super) exact_xi: Option<f64>,
}

impl<A: Field> ChainPoint<A> {
    /// The shape vector over the cell's dofs in the order [a, b, i], as `f64`.
    pub fn shape_values(&self) -> Vec<f64> {
        self.shape.iter().map(|&v| to_f64::<A>(v)).collect()
    }

    /// The place inside the cell's exact span, for a point of [`PeriodicCell::exact_point`].
    pub fn exact_position(&self) -> Option<f64> {
        self.exact_xi
    }
}
