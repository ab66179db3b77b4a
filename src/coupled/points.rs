//! The rail seen from `W` contacts: the receptance matrix `G(ω)` (`W × W`, m/N) for any
//! `W ≥ 1` and any positions, several contacts in one span allowed, for every track.
//!
//! `G[i][j]` is the rail displacement at contact `i` due to a unit upward force on the rail at
//! contact `j`. One trait, [`PointReceptance`], implemented by the symplectic infinite track
//! ([`super::rail::SymplecticRail`], its general LAPACK path; the two-dof kernel where the
//! model has exactly four contacts and asks for it), a periodic pattern of spans
//! ([`PatternRail`]), the finite clamped FEM track ([`crate::track::fem::FemTrack`]) and the
//! rigid track ([`RigidRail`], `G = 0`).
//!
//! # Propagation between contacts (eq. 15, for `W` points)
//! On the infinite chain solved at one frequency ([`InfiniteChain`]), a unit load at point `j`
//! in cell `c_j` gives the loaded cell's faces `q_j = [u_a; u_b] = Z⁻¹ p*_j` (eq. 14). A point
//! `i` in the same cell sees `p*_iᵀ q_j` plus the clamped-interior term; a point to the right
//! (`c_i > c_j`) sees the interfaces `u_{c_i} = T_a^{c_i − c_j − 1} u_b` and
//! `u_{c_i + 1} = T_a u_{c_i}`, a point to the left (`c_i < c_j`) the interfaces
//! `u_{c_i + 1} = T_b^{c_j − c_i − 1} u_a` and `u_{c_i} = T_b u_{c_i + 1}`. The points are
//! visited in the order of their cells, so that each load walks once to the right and once to
//! the left, by binary powers of `T_a`, `T_b` (formed once per frequency): the work per
//! frequency is `W²` small products times the bits of the gaps between neighbouring contacts.
//! Every ordered pair is computed (loads to the right with `T_a`, to the left with `T_b`):
//! nothing mirrors `G`, so its symmetry (reciprocity) is a check, not an assumption.

// Small dense loops over interface dofs: index arithmetic reads better than iterator chains.
#![allow(clippy::needless_range_loop)]

use super::rail::{PatternRail, RigidRail, SymplecticRail};
use super::Solver;
use crate::error::{Error, Result};
use crate::linalg::dotu;
use crate::periodic::{InfiniteChain, PreparedPoint};
use crate::scalar::Field;
use ndarray::Array2;
use std::fmt::Debug;

/// How `G` was obtained at one frequency.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointsSolution {
    /// The algorithm that computed it.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, if it did.
    pub fallback: Option<String>,
}

/// A track as a vehicle with any number of contacts sees it: the rail receptance between the
/// contact points (module docs).
pub trait PointReceptance<A: Field>: Debug + Send + Sync {
    /// Writes `G` (m/N) at `omega` (rad/s; finite and > 0, checked by the caller) into `g`,
    /// `W × W` for the track's `W` points (the rigid track takes any `W`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `g` for a matrix of the wrong shape; [`Error::Singular`]
    /// at a resonance the solver cannot pass; [`Error::NonFinite`] when the result overflows.
    fn receptance_into(&self, omega: f64, g: &mut Array2<A>) -> Result<PointsSolution>;

    /// The number of points, `None` for a track that takes any number (the rigid track).
    fn points(&self) -> Option<usize>;

    /// The solver used when nothing falls back.
    fn solver(&self) -> Solver;
}

fn check_shape<A: Field>(g: &Array2<A>, w: usize) -> Result<()> {
    if g.dim() == (w, w) {
        Ok(())
    } else {
        Err(Error::InvalidInput {
            name: "g",
            reason: format!(
                "{}x{} (must be {w}x{w}, one row and column per contact)",
                g.nrows(),
                g.ncols()
            ),
        })
    }
}

fn check_finite<A: Field>(g: &Array2<A>, omega: f64) -> Result<()> {
    if crate::linalg::all_finite(g) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "rail receptance",
            omega,
        })
    }
}

/// `u ← P u` for a square `P` in standard layout, through `tmp` (both of length `P`'s order).
#[inline]
fn apply<A: Field>(p: &Array2<A>, u: &mut [A], tmp: &mut [A]) {
    let n = u.len();
    for (r, t) in tmp.iter_mut().enumerate().take(n) {
        let row = p.row(r);
        let mut s = A::zero();
        for c in 0..n {
            s += row[c] * u[c];
        }
        *t = s;
    }
    u.copy_from_slice(&tmp[..n]);
}

/// `u ← T^d u` by the binary powers `powers[k] = T^(2^k)`.
#[inline]
fn advance<A: Field>(powers: &[Array2<A>], d: u64, u: &mut [A], tmp: &mut [A]) {
    let mut d = d;
    let mut k = 0;
    while d > 0 {
        if d & 1 == 1 {
            apply(&powers[k], u, tmp);
        }
        d >>= 1;
        k += 1;
    }
}

/// `T, T², T⁴, …` up to the power that covers `gap` steps (at least `T` itself).
fn binary_powers<A: Field>(t: &Array2<A>, gap: u64) -> Vec<Array2<A>> {
    let bits = (u64::BITS - gap.leading_zeros()).max(1) as usize;
    let mut p = Vec::with_capacity(bits);
    p.push(t.clone());
    for k in 1..bits {
        let next = p[k - 1].dot(&p[k - 1]);
        p.push(next);
    }
    p
}

/// `G` between the prepared points `pts` of one solved chain, written into `g` (module docs:
/// every ordered pair, each load walking once right and once left through the points sorted
/// by cell).
pub(crate) fn chain_receptance_into<A: Field>(
    chain: &InfiniteChain<A>,
    pts: &[PreparedPoint<A>],
    g: &mut Array2<A>,
) {
    let w = pts.len();
    let n = chain.ta().nrows();
    let mut order: Vec<usize> = (0..w).collect();
    order.sort_by_key(|&i| pts[i].cell());
    let (lo, hi) = match (order.first(), order.last()) {
        (Some(&a), Some(&b)) => (pts[a].cell(), pts[b].cell()),
        _ => return,
    };
    let gap = hi.abs_diff(lo);
    let pa = binary_powers(chain.ta(), gap);
    let pb = binary_powers(chain.tb(), gap);
    let mut u = vec![A::zero(); n];
    let mut tmp = vec![A::zero(); n];
    let mut other = vec![A::zero(); n];
    for (pos, &j) in order.iter().enumerate() {
        let load = &pts[j];
        let cj = load.cell();
        let q = chain.loaded_faces(load);
        // the same cell (its neighbours in `order`, both ways)
        for &i in order.iter() {
            let obs = &pts[i];
            if obs.cell() == cj {
                g[[i, j]] = dotu(obs.load().view(), q.view())
                    + chain.clamped_interior_receptance(obs, load);
            }
        }
        // to the right: u at interface k, starting at k = c_j + 1 with face b
        for r in 0..n {
            u[r] = q[n + r];
        }
        let mut k = cj + 1;
        for &i in order[pos..].iter() {
            let obs = &pts[i];
            let ci = obs.cell();
            if ci <= cj {
                continue;
            }
            advance(&pa, ci.abs_diff(k), &mut u, &mut tmp);
            k = ci;
            other.copy_from_slice(&u);
            apply(&pa[0], &mut other, &mut tmp);
            let l = obs.load();
            let mut s = A::zero();
            for r in 0..n {
                s += l[r] * u[r] + l[n + r] * other[r];
            }
            g[[i, j]] = s;
        }
        // to the left: u at interface k, starting at k = c_j with face a
        for r in 0..n {
            u[r] = q[r];
        }
        let mut k = cj;
        for &i in order[..pos].iter().rev() {
            let obs = &pts[i];
            let ci = obs.cell();
            if ci >= cj {
                continue;
            }
            // u at interface c_i + 1 (right face of the observed cell), then c_i
            advance(&pb, k.abs_diff(ci + 1), &mut u, &mut tmp);
            k = ci + 1;
            other.copy_from_slice(&u);
            apply(&pb[0], &mut other, &mut tmp);
            let l = obs.load();
            let mut s = A::zero();
            for r in 0..n {
                s += l[r] * other[r] + l[n + r] * u[r];
            }
            g[[i, j]] = s;
        }
    }
}

impl<A: Field> SymplecticRail<A> {
    /// `G` between the rail points by the general path: the chain by LAPACK (eqs 11–14), the
    /// points by [`chain_receptance_into`].
    pub(crate) fn by_points(&self, omega: f64, g: &mut Array2<A>) -> Result<()> {
        let chain = self.track().solve_unchecked(omega)?;
        let pts: Vec<_> = self.points().iter().map(|p| chain.prepare(p)).collect();
        chain_receptance_into(&chain, &pts, g);
        Ok(())
    }
}

impl<A: Field> PointReceptance<A> for SymplecticRail<A> {
    fn receptance_into(&self, omega: f64, g: &mut Array2<A>) -> Result<PointsSolution> {
        check_shape(g, self.points().len())?;
        if self.has_kernel() {
            // four contacts and the model asked for the kernel: the paper's fast path
            let r = super::RailReceptance::contact_receptance(self, omega)?;
            for (i, row) in r.g.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    g[[i, j]] = *v;
                }
            }
            return Ok(PointsSolution {
                solver: r.solver,
                fallback: r.fallback,
            });
        }
        self.by_points(omega, g)?;
        check_finite(g, omega)?;
        Ok(PointsSolution {
            solver: Solver::Lapack,
            fallback: None,
        })
    }

    fn points(&self) -> Option<usize> {
        Some(SymplecticRail::points(self).len())
    }

    fn solver(&self) -> Solver {
        super::RailReceptance::solver(self)
    }
}

impl<A: Field> PointReceptance<A> for PatternRail<A> {
    fn receptance_into(&self, omega: f64, g: &mut Array2<A>) -> Result<PointsSolution> {
        check_shape(g, self.chain_points().len())?;
        let (chain, solver, fallback) = self.chain(omega)?;
        let pts: Vec<_> = self
            .chain_points()
            .iter()
            .map(|p| chain.prepare(p))
            .collect();
        chain_receptance_into(&chain, &pts, g);
        check_finite(g, omega)?;
        Ok(PointsSolution { solver, fallback })
    }

    fn points(&self) -> Option<usize> {
        Some(self.chain_points().len())
    }

    fn solver(&self) -> Solver {
        Solver::CyclicReduction
    }
}

impl<A: Field> PointReceptance<A> for crate::track::fem::FemTrack<A> {
    fn receptance_into(&self, omega: f64, g: &mut Array2<A>) -> Result<PointsSolution> {
        check_shape(g, self.contact_points())?;
        g.assign(&self.receptance_matrix(omega)?);
        check_finite(g, omega)?;
        Ok(PointsSolution {
            solver: Solver::BandedFem,
            fallback: None,
        })
    }

    fn points(&self) -> Option<usize> {
        Some(self.contact_points())
    }

    fn solver(&self) -> Solver {
        Solver::BandedFem
    }
}

impl<A: Field> PointReceptance<A> for RigidRail {
    fn receptance_into(&self, _omega: f64, g: &mut Array2<A>) -> Result<PointsSolution> {
        check_shape(g, g.nrows())?;
        g.fill(A::zero());
        Ok(PointsSolution {
            solver: Solver::Rigid,
            fallback: None,
        })
    }

    fn points(&self) -> Option<usize> {
        None
    }

    fn solver(&self) -> Solver {
        Solver::Rigid
    }
}
