//! The finite-element track of the paper's verification (Section 6, Fig. 6): the rail beam of
//! finite length with clamped ends, each end at least `margin` (default 20 m) from the nearest
//! wheel, on the same discrete pad–sleeper–ballast–subgrade supports and with the same hysteretic
//! damping. It is the [`FiniteChain`] of the track's own cells, assembled directly (no waves)
//! and solved as a band matrix, one factorisation per frequency for the four contact loads.
//!
//! The ends lie on sleeper positions (whole cells), so the actual margin is the requested one
//! rounded up to a whole number of spans.

use crate::error::{Error, Result};
use crate::periodic::{ChainPoint, FiniteChain};
use crate::scalar::{re, Field};
use crate::track::Track;
use ndarray::Array2;

/// Default distance from each clamped end to the nearest wheel, m (Section 6: 20 m).
pub const DEFAULT_MARGIN: f64 = 20.0;

/// A finite clamped track under a set of contact points.
#[derive(Debug, Clone)]
pub struct FemTrack<A: Field> {
    chain: FiniteChain<A>,
    points: Vec<ChainPoint<A>>,
    first_cell: i64,
    cells: usize,
}

impl<A: Field> FemTrack<A> {
    /// The finite track of `track`'s cells covering the contact points `x` (track coordinates,
    /// m) with at least `margin` (m, > 0) of rail beyond the first and last of them.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive or non-finite margin, or a track longer than
    /// 10⁶ cells; [`Error::InvalidInput`] naming `rail_element` for the exact span.
    pub fn new(track: &Track<A>, x: &[f64], margin: f64) -> Result<Self> {
        crate::error::positive("margin", margin)?;
        if track.params().rail_element == crate::track::RailElement::Exact {
            return Err(Error::InvalidInput {
                name: "rail_element",
                reason: "the FEM track takes finite rail elements (rail_element = \"finite\")"
                    .into(),
            });
        }
        let l = track.params().sleeper_spacing;
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min) - margin;
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max) + margin;
        let first = (lo / l).floor();
        let last = (hi / l).ceil();
        let cells = last - first;
        if !(cells.is_finite() && (1.0..=1e6).contains(&cells)) {
            return Err(Error::InvalidParameter {
                name: "margin",
                value: margin,
                allowed: "such that the finite track has at most 1e6 spans",
            });
        }
        let (first, cells) = (first as i64, cells as usize);
        let chain = FiniteChain::new(track.cell().clone(), first, cells)?;
        let points = x.iter().map(|&xi| track.rail_point(xi)).collect();
        Ok(Self {
            chain,
            points,
            first_cell: first,
            cells,
        })
    }

    /// Number of sleeper spans of the finite rail.
    pub fn spans(&self) -> usize {
        self.cells
    }

    /// Index of the first cell.
    pub fn first_cell(&self) -> i64 {
        self.first_cell
    }

    /// Number of contact points.
    pub fn contact_points(&self) -> usize {
        self.points.len()
    }

    /// Number of unknowns of the banded system.
    pub fn unknowns(&self) -> usize {
        self.chain.unknowns()
    }

    /// The rail receptance matrix between the contact points at `omega` (rad/s), m/N.
    ///
    /// # Errors
    /// [`Error::Singular`] at a resonance of the clamped track.
    pub fn receptance_matrix(&self, omega: f64) -> Result<Array2<A>> {
        let sol = self.chain.solve(re::<A>(omega))?;
        let m = self.points.len();
        let mut g = Array2::<A>::zeros((m, m));
        for j in 0..m {
            let u = sol.response(&self.points[j])?;
            for i in 0..m {
                g[[i, j]] = sol.observe(&u, &self.points[i])?;
            }
        }
        Ok(g)
    }
}
