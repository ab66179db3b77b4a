//! The coupled vehicle–track system (the paper's Section 5, eqs 17–29).
//!
//! # Contact (eq. 22)
//! `f_i = k_h (u_t,i + r_i − u_w,i)`, compression positive; `f_i` acts upward on wheelset `i`
//! and downward on the rail, through the shape functions at the contact point (eqs 18b, 19).
//!
//! # The layers
//! - [`rail`]: the rail seen from the four contacts, `G(ω)` (m/N), behind one trait,
//!   [`RailReceptance`], that the symplectic infinite track, the finite FEM track and the rigid
//!   track implement.
//! - [`coupling`](self#receptance-coupling-eq-22): receptance coupling of the vehicle with `G`,
//!   once, for every track:
//!   ```text
//!     (G + H_ww + I/k_h) f = r,     u_v = H_v E f,     u_t = −G f
//!   ```
//! - The paper's 26×26 system (eqs 25–28), [`CoupledModel::transfer_26`]: the reference
//!   formulation receptance coupling is checked against.
//! - [`Transfer`] and [`Response`]: the 18 outputs per input and the responses derived from
//!   them (eq. 7).
//! - [`sweep`]: PEM over a frequency grid (eqs 9, 29), serial or parallel.
//! - Any vehicle with `W` contacts ([`crate::vehicle::LinearVehicle`], trains too) on every
//!   track: [`points`] gives the `W × W` rail receptance, [`VehicleTrackModel`] the one
//!   coupling `(G + H_cc + K_h⁻¹) f = r`, `u_v = H_v E f`, `u_t = −G f` and PEM with `W` lags
//!   (the rigid track is its `G = 0` case); [`filon::variances_of`] its σ by the same quadrature as the
//!   paper's model.
//!
//! # Receptance coupling (eq. 22)
//! With the vehicle receptance `H_v = (K_v^d)⁻¹` (eq. 17) and its wheel block `H_ww`, the four
//! contact forces solve a 4×4 system per frequency; the vehicle and rail displacements follow.
//!
//! # Plans
//! Which algorithm computes `G` is chosen once per model (a [`Plan`]): the fixed-size
//! two-dof-interface kernel for every Euler–Bernoulli track cell, LAPACK for larger interfaces,
//! the banded solver for the FEM track. A frequency the kernel declines is solved by LAPACK and
//! reported ([`Transfer::fallback`], [`sweep::PsdSweep::fallbacks`]), never hidden.
//!
//! # Outputs
//! A [`Transfer`] is the complex transfer matrix from the four irregularity inputs `r_1…r_4`
//! (m) to the 18 outputs — the 10 vehicle displacements, the 4 wheelset–rail forces and the 4
//! rail displacements at the contact points.

mod coupling;
pub mod digits;
pub mod filon;
mod model;
mod plan;
pub mod points;
pub mod rail;
mod reference;
mod response;
pub mod sweep;
mod vehicle_track;

pub use model::{CoupledModel, TrackModel};
pub use plan::{Plan, Solver, SolverChoice};
pub use points::{PointReceptance, PointsSolution};
pub use rail::{ContactReceptance, PatternRail, RailReceptance, RailSolution};
pub use response::{PseudoResponse, Response, Transfer, TransferArray};
pub use sweep::{psd_from_transfers, Fallback, PsdSweep};
pub use vehicle_track::{VehicleTrackModel, VehicleTrackResponse, VehicleTrackTransfer};

use crate::error::{Error, Result};
use crate::scalar::Field;
use crate::vehicle::VEHICLE_DOFS;
use ndarray::Array2;

/// Number of wheelsets.
pub const WHEELS: usize = 4;
/// Row of the first wheel–rail force in a [`Transfer`].
pub const FORCE_ROW0: usize = VEHICLE_DOFS;
/// Row of the first rail displacement in a [`Transfer`].
pub const RAIL_ROW0: usize = VEHICLE_DOFS + WHEELS;
/// Number of output rows of a [`Transfer`].
pub const OUTPUTS: usize = VEHICLE_DOFS + 2 * WHEELS;
/// The most sleeper spans between the first and the last wheelset: the work per frequency of
/// propagating waves between contacts grows with their distance in spans, so it is bounded here.
pub const MAX_SPANS_APART: f64 = 1e5;
/// The largest |x| / l of a contact point: cell indices stay exact integers and offsets in a
/// span keep their digits.
pub const MAX_CELL_INDEX: f64 = 1e12;

/// The transfer matrix as a fixed-size array `[output][input]` (rows as [`Transfer`]).
pub(crate) type StackMatrix<A> = [[A; WHEELS]; OUTPUTS];

fn check_finite<A: Field>(h: &Array2<A>, omega: f64) -> Result<()> {
    if crate::linalg::all_finite(h) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "transfer matrix",
            omega,
        })
    }
}
