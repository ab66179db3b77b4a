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
//! vehicle    Table 1, 10-dof M_v, C_v, K_v (eq. 17), linearised Hertz k_h (Section 2)
//! irregularity  one-sided S_r(Ω): the paper's eq. 30, FRA 1–6, German, tabulated
//! pem        pseudo excitation for lagged coherent inputs, and the direct H* S Hᵀ (eqs 3–6)
//! coupled    receptance coupling (fast) and the paper's 26×26 system (eqs 25–28); PSDs (eq. 29)
//! stats      PSD containers, grids, σ by integration
//! indices    band σ, 1/3-octave bands, ISO 2631-1 Wk, Sperling W_z, wheel–rail force statistics
//! scenario   TOML scenario files (every key optional, the paper's defaults), runs and outputs
//! parallel   rayon sweeps over frequencies and cases, bit-identical to serial
//! fast       the allocation-free per-frequency core for 2-dof-interface track cells
//! fem        the finite clamped FEM track of the paper's verification (banded)
//! banded     banded LU (finite chains, FEM track)
//! figures    the computations behind each figure
//! summary    every statement of Section 6 beside the library's result, with a verdict
//! ```
//!
//! ## Conventions (stated once)
//! - **Units**: SI everywhere in the API (kg, m, N, s, rad); speeds in m/s. Frequencies are
//!   angular (rad/s) unless a name ends in `_hz`.
//! - **Time dependence**: harmonic quantities are complex amplitudes of `e^{iωt}`.
//! - **Signs**: displacements positive upward.
//! - **Track damping**: hysteretic, `D(ω) = e^{iν}K − ω²M` for the whole cell (eq. 16).
//!   The vehicle has viscous damping `C_v`.
//! - **Contact**: `f_i = k_h (u_rail,i + r_i − u_w,i)`, compression positive; `+f` on the
//!   wheelset, `−N(ξ) f` on the rail. Forces are reported per wheelset and per wheel (half).
//! - **PSDs**: one-sided. `S_r(Ω)` per rad/m; `S̃(ω) = S_r(ω/V)/V` per rad/s;
//!   `σ² = ∫₀^∞ S(ω) dω`. Containers store per rad/s and convert to per Hz (`S(f) = 2π S(ω)`);
//!   frequency axes are ascending.
//! - **Geometry**: wheelset 1 leads; wheelsets 2–4 are `2l_t`, `2l_c`, `2l_c + 2l_t` behind it,
//!   at increasing track coordinate; lags `t_j = d_j / V`.
//! - **Scalars**: every solver is generic over [`Field`] (`c32` or `c64`).
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]
#![deny(clippy::float_cmp)]

pub mod coupled;
pub mod error;
pub mod indices;
pub mod irregularity;
mod linalg;
#[cfg(feature = "study")]
pub mod paper;
pub mod pem;
pub mod periodic;
pub mod scalar;
pub mod stats;
#[cfg(feature = "proptest")]
pub mod strategies;
#[cfg(feature = "study")]
pub mod study;
pub mod track;
pub mod vehicle;

pub use coupled::sweep::single_threaded_blas;
pub use error::{Error, Result};
pub use scalar::{c32, c64, Field};
