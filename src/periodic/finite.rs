//! The finite clamped chain, assembled directly and solved banded: the independent oracle of
//! the infinite chain, and the paper's FEM verification track.

use super::*;
use crate::error::{Error, Result};
use crate::scalar::{to_f64, Field};

/// A finite chain of `cells` identical cells with both end interfaces clamped, assembled directly
/// (no waves) and solved as a band matrix. The independent oracle for [`InfiniteChain`]: away
/// from the ends and with damping, its receptances tend to the infinite chain's as the chain
/// grows; it is also the paper's FEM verification model when the cell is a track cell.
///
/// Cells are numbered `first_cell .. first_cell + cells`; global dofs are ordered cell by cell as
/// [interface c, interior c], then the last interface, with the two end interfaces removed.
#[derive(Debug, Clone)]
pub struct FiniteChain<A: Field> {
    pub(super) cell: PeriodicCell<A>,
    pub(super) first: i64,
    pub(super) cells: usize,
}

/// A finite chain factorised at one frequency.
#[derive(Debug, Clone)]
pub struct FiniteChainSolution<A: Field> {
    pub(super) chain: FiniteChain<A>,
    pub(super) lu: super::banded::BandLu<A>,
    pub(super) omega: f64,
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

    /// Visits every entry of a cell matrix as it lands in the clamped chain: `add(global row,
    /// global column, local row, local column)` for each cell and each pair of unclamped dofs
    /// (the one assembly loop, for the frequency-domain solve and the time integrator).
    pub(crate) fn assemble(&self, mut add: impl FnMut(usize, usize, usize, usize)) {
        let nd = self.cell.dofs;
        for c in 0..self.cells {
            for r in 0..nd {
                let Some(gr) = self.global(c, r) else {
                    continue;
                };
                for s in 0..nd {
                    if let Some(gs) = self.global(c, s) {
                        add(gr, gs, r, s);
                    }
                }
            }
        }
    }

    /// The first cell's index and the number of cells.
    pub(crate) fn span(&self) -> (i64, usize) {
        (self.first, self.cells)
    }

    /// Global unknown of local dof `j` (order [a, b, i]) of cell `c` (0-based), or `None` if
    /// it is clamped.
    pub(crate) fn global(&self, c: usize, j: usize) -> Option<usize> {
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
        let mut band = super::banded::BandMatrix::zeros(self.unknowns(), bw, bw);
        self.assemble(|gr, gs, r, s| band.add(gr, gs, d[[r, s]]));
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
        if p.exact_xi.is_some() {
            return Err(Error::InvalidInput {
                name: "point",
                reason: "a point inside an exact span: the finite chain takes points of finite elements only".into(),
            });
        }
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
