//! # railvib
//!
//! Random vibration of coupled vehicle–track systems by the symplectic (wave-propagation) method
//! and the pseudo-excitation method, after F. Lu, D. Kennedy, F.W. Williams, J.H. Lin,
//! "Symplectic analysis of vertical random vibration for coupled vehicle–track systems",
//! J. Sound Vib. 317 (2008) 236–249.
//!
//! ## Map of the crate
//! ```text
//! periodic   any periodic cell: condensation, S(ω), waves μ, 1/μ, P_a, P_b, receptances (eqs 10–16)
//! track      Table 2, Euler–Bernoulli cell with n elements per span (Section 4.2)
//! ```
//!
//! ## Conventions (stated once)
//! - **Units**: SI everywhere in the API (kg, m, N, s, rad); speeds in m/s. Frequencies are
//!   angular (rad/s) unless a name ends in `_hz`.
//! - **Time dependence**: harmonic quantities are complex amplitudes of `e^{iωt}`.
//! - **Signs**: displacements positive upward.
//! - **Track damping**: hysteretic, `D(ω) = e^{iν}K − ω²M` for the whole cell (eq. 16).
//! - **Scalars**: every solver is generic over [`Field`] (`c32` or `c64`).
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]
#![deny(clippy::float_cmp)]

pub mod banded;
pub mod error;
pub mod figures;
mod linalg;
pub mod output;
pub mod periodic;
#[cfg(feature = "plot")]
pub mod plot;
pub mod scalar;
pub mod track;

pub use error::{Error, Result};
pub use scalar::{c32, c64, Field};
