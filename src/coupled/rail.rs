//! The rail seen from the four contacts: the receptance matrix `G(ω)` (m/N), `G[i][j]` the rail
//! displacement under wheelset `i` due to a unit upward force on the rail at
//! contact `j`. One trait, implemented by the three tracks of the paper: the infinite periodic
//! track by the symplectic method ([`SymplecticRail`]), the finite clamped FEM track
//! ([`crate::track::fem::FemTrack`]) and the rigid track ([`RigidRail`]).

use super::{Solver, WHEELS};
use crate::error::{Error, Result};
use crate::periodic::kernel2::TwoDofKernel;
use crate::periodic::ChainPoint;
use crate::scalar::Field;
use crate::track::Track;
use std::fmt::Debug;

/// The 4×4 rail receptance between the contacts, `[observed][loaded]`, m/N.
pub type ContactReceptance<A> = [[A; WHEELS]; WHEELS];

/// `G` at one frequency and how it was obtained.
#[derive(Debug, Clone)]
pub struct RailSolution<A: Field> {
    /// The receptance matrix, m/N.
    pub g: ContactReceptance<A>,
    /// The algorithm that computed it.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, if it did.
    pub fallback: Option<String>,
}

/// A track as the vehicle sees it: the rail receptance between the contact points.
pub trait RailReceptance<A: Field>: Debug + Send + Sync {
    /// `G` at `omega` (rad/s; finite and > 0, checked by the caller). Must not allocate on the
    /// planned path if the caller is to be allocation-free.
    ///
    /// # Errors
    /// [`Error::Singular`] at a resonance the solver cannot pass; [`Error::NonFinite`] when
    /// the result overflows.
    fn contact_receptance(&self, omega: f64) -> Result<RailSolution<A>>;

    /// The solver used when nothing falls back.
    fn solver(&self) -> Solver;
}

/// The infinite periodic track by the symplectic method (Section 4), between four rail points.
#[derive(Debug, Clone)]
pub struct SymplecticRail<A: Field> {
    track: Track<A>,
    points: Vec<ChainPoint<A>>,
    kernel: Option<TwoDofKernel<A>>,
    strict: bool,
}

impl<A: Field> SymplecticRail<A> {
    /// The track between the rail points at `x` (m, any number of them), LAPACK only.
    pub(crate) fn lapack(track: Track<A>, x: &[f64]) -> Self {
        let points = x.iter().map(|&xi| track.rail_point(xi)).collect();
        Self {
            track,
            points,
            kernel: None,
            strict: false,
        }
    }

    /// Why the two-dof kernel cannot take this track and these points, or `None`.
    pub(crate) fn kernel_unsuitable(&self) -> Option<String> {
        let cells: [i64; WHEELS] = std::array::from_fn(|w| self.points[w].cell);
        TwoDofKernel::unsuitable(self.track.cell(), &cells)
    }

    /// Uses the two-dof kernel (`strict`: a declined frequency is an error).
    pub(crate) fn with_kernel(mut self, x: &[f64; WHEELS], strict: bool) -> Result<Self> {
        let cells: [i64; WHEELS] = std::array::from_fn(|w| self.points[w].cell);
        let shapes: [Vec<f64>; WHEELS] =
            std::array::from_fn(|w| self.track.rail_shape(self.track.locate(x[w]).1).to_vec());
        let exact_xi = self
            .points
            .iter()
            .map(|p| p.exact_position())
            .collect::<Option<Vec<f64>>>()
            .map(|v| std::array::from_fn(|w| v[w]));
        self.kernel = Some(TwoDofKernel::new(
            self.track.cell(),
            cells,
            &shapes,
            exact_xi,
        )?);
        self.strict = strict;
        Ok(self)
    }

    /// Whether the two-dof kernel is planned.
    pub(crate) fn has_kernel(&self) -> bool {
        self.kernel.is_some()
    }

    /// Without the kernel.
    pub(crate) fn without_kernel(mut self) -> Self {
        self.kernel = None;
        self.strict = false;
        self
    }

    /// The track.
    pub fn track(&self) -> &Track<A> {
        &self.track
    }

    /// The rail points at the contacts.
    pub fn points(&self) -> &[ChainPoint<A>] {
        &self.points
    }

    fn by_lapack(&self, omega: f64) -> Result<ContactReceptance<A>> {
        let chain = self.track.solve_unchecked(omega)?;
        let pts: Vec<_> = self.points.iter().map(|p| chain.prepare(p)).collect();
        Ok(std::array::from_fn(|i| {
            std::array::from_fn(|j| chain.receptance(&pts[i], &pts[j]))
        }))
    }
}

impl<A: Field> RailReceptance<A> for SymplecticRail<A> {
    #[inline]
    fn contact_receptance(&self, omega: f64) -> Result<RailSolution<A>> {
        let (g, solver, fallback) = match &self.kernel {
            Some(k) => match k.receptance(omega) {
                Ok(g) => (g, Solver::TwoDofKernel, None),
                Err(e) if self.strict => return Err(e),
                Err(e) => (self.by_lapack(omega)?, Solver::Lapack, Some(e.to_string())),
            },
            None => (self.by_lapack(omega)?, Solver::Lapack, None),
        };
        finite(&g, omega)?;
        Ok(RailSolution {
            g,
            solver,
            fallback,
        })
    }

    fn solver(&self) -> Solver {
        if self.kernel.is_some() {
            Solver::TwoDofKernel
        } else {
            Solver::Lapack
        }
    }
}

/// The rigid track of Section 6 (Fig. 7): the rail does not move.
#[derive(Debug, Clone, Copy, Default)]
pub struct RigidRail;

impl<A: Field> RailReceptance<A> for RigidRail {
    fn contact_receptance(&self, _omega: f64) -> Result<RailSolution<A>> {
        Ok(RailSolution {
            g: [[A::zero(); WHEELS]; WHEELS],
            solver: Solver::Rigid,
            fallback: None,
        })
    }

    fn solver(&self) -> Solver {
        Solver::Rigid
    }
}

impl<A: Field> RailReceptance<A> for crate::track::fem::FemTrack<A> {
    fn contact_receptance(&self, omega: f64) -> Result<RailSolution<A>> {
        let m = self.receptance_matrix(omega)?;
        if m.dim() != (WHEELS, WHEELS) {
            return Err(Error::InvalidInput {
                name: "FEM track",
                reason: format!("{} contact points (the vehicle has {WHEELS})", m.nrows()),
            });
        }
        let g = std::array::from_fn(|i| std::array::from_fn(|j| m[[i, j]]));
        finite(&g, omega)?;
        Ok(RailSolution {
            g,
            solver: Solver::BandedFem,
            fallback: None,
        })
    }

    fn solver(&self) -> Solver {
        Solver::BandedFem
    }
}

fn finite<A: Field>(g: &ContactReceptance<A>, omega: f64) -> Result<()> {
    // x·0 is 0 for a finite x and NaN for ±∞ or NaN, so the sum is 0 exactly when every part
    // is finite (no branch per entry)
    let zero = crate::scalar::re::<A>(0.0);
    let s = g
        .iter()
        .flatten()
        .fold(zero, |s, z| s + z.re() * zero + z.im() * zero);
    if num_traits::Zero::is_zero(&s) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "rail receptance",
            omega,
        })
    }
}

/// A periodic pattern of spans ([`crate::track::pattern::Pattern`]) between four rail points,
/// solved per frequency by cyclic reduction ([`crate::periodic::PeriodicCell::solve_by_reduction`]);
/// where that cannot converge (a wave on the unit circle, ν = 0) by the transfer matrix, reported
/// as a fallback.
#[derive(Debug, Clone)]
pub struct PatternRail<A: Field> {
    pattern: crate::track::pattern::Pattern,
    cell: crate::periodic::PeriodicCell<A>,
    points: Vec<ChainPoint<A>>,
}

impl<A: Field> PatternRail<A> {
    /// The pattern between the rail points at `x` (m, pattern coordinates).
    ///
    /// # Errors
    /// As [`crate::track::pattern::Pattern::cell`].
    pub fn new(pattern: &crate::track::pattern::Pattern, x: &[f64; WHEELS]) -> Result<Self> {
        Self::at(pattern, x)
    }

    /// The pattern between the rail points at `x` (m, pattern coordinates; any number of
    /// them, several in one span allowed).
    ///
    /// # Errors
    /// As [`crate::track::pattern::Pattern::cell`].
    pub fn at(pattern: &crate::track::pattern::Pattern, x: &[f64]) -> Result<Self> {
        let cell = pattern.cell::<A>()?;
        let points = x.iter().map(|&xi| pattern.rail_point(&cell, xi)).collect();
        Ok(Self {
            pattern: pattern.clone(),
            cell,
            points,
        })
    }

    /// The pattern.
    pub fn pattern(&self) -> &crate::track::pattern::Pattern {
        &self.pattern
    }

    /// The rail points.
    pub(crate) fn chain_points(&self) -> &[ChainPoint<A>] {
        &self.points
    }

    /// The chain at `omega` (rad/s, validated by the caller): cyclic reduction, the transfer
    /// matrix where that cannot converge (reported).
    pub(crate) fn chain(
        &self,
        omega: f64,
    ) -> Result<(crate::periodic::InfiniteChain<A>, Solver, Option<String>)> {
        let w = crate::scalar::re::<A>(omega);
        Ok(match self.cell.solve_by_reduction(w) {
            Ok(c) => (c, Solver::CyclicReduction, None),
            Err(e) => (self.cell.solve(w)?, Solver::Lapack, Some(e.to_string())),
        })
    }
}

impl<A: Field> RailReceptance<A> for PatternRail<A> {
    fn contact_receptance(&self, omega: f64) -> Result<RailSolution<A>> {
        let (chain, solver, fallback) = self.chain(omega)?;
        let pts: Vec<_> = self.points.iter().map(|p| chain.prepare(p)).collect();
        let g =
            std::array::from_fn(|i| std::array::from_fn(|j| chain.receptance(&pts[i], &pts[j])));
        finite(&g, omega)?;
        Ok(RailSolution {
            g,
            solver,
            fallback,
        })
    }

    fn solver(&self) -> Solver {
        Solver::CyclicReduction
    }
}

#[cfg(test)]
mod tests {
    use crate::error::Error;
    use crate::scalar::{c32, c64};

    /// The branch-free finiteness check: one NaN or infinite part anywhere refuses (naming
    /// the rail receptance); huge, tiny, signed-zero and ordinary entries pass.
    #[test]
    fn finite_refuses_any_nan_or_infinity_and_nothing_else() {
        let mut g = [[c64::new(1e300, -1e-300); 4]; 4];
        g[1][2] = c64::new(-0.0, 0.0);
        assert!(super::finite(&g, 1.0).is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (i, j, im) in [(0, 0, false), (3, 1, true), (2, 3, false)] {
                let mut b = g;
                b[i][j] = if im {
                    c64::new(1.0, bad)
                } else {
                    c64::new(bad, 1.0)
                };
                match super::finite(&b, 7.0) {
                    Err(Error::NonFinite { what, omega }) => {
                        assert_eq!((what, omega), ("rail receptance", 7.0));
                    }
                    other => panic!("{bad} at ({i}, {j}): {other:?}"),
                }
            }
        }
        let mut h = [[c32::new(3e38, 1e-38); 4]; 4];
        assert!(super::finite(&h, 1.0).is_ok());
        h[2][0] = c32::new(f32::INFINITY, 0.0);
        assert!(super::finite(&h, 1.0).is_err());
    }
}
