//! # railvib
//!
//! Random vibration of coupled vehicle–track systems by the symplectic (wave-propagation) method
//! and the pseudo-excitation method, after F. Lu, D. Kennedy, F.W. Williams, J.H. Lin,
//! "Symplectic analysis of vertical random vibration for coupled vehicle–track systems",
//! J. Sound Vib. 317 (2008) 236–249.
//!
//! ## Quick start: the paper's three σ (Section 6, Fig. 6)
//! ```
//! use railvib::coupled::{CoupledModel, Response};
//! use railvib::irregularity::PaperComposite;
//! use railvib::stats::{breakpoints_hz, converged_grid, defaults};
//! use railvib::{c64, track::TrackParams, vehicle::VehicleParams};
//!
//! let (vehicle, track) = (VehicleParams::default(), TrackParams::default()); // Tables 1, 2
//! let model = CoupledModel::<c64>::new(&vehicle, &track, 0.5 * track.sleeper_spacing)?;
//! let (speed, spectrum) = (defaults::SPEED, PaperComposite::new()); // 100 km/h, eq. 30
//! // a grid on which σ converges: it resolves the ripple of the wheelsets' time lags
//! let ripple_hz = speed / vehicle.wheel_distances()[3];
//! let breaks = breakpoints_hz(&spectrum, speed);
//! let f_hz = converged_grid(0.5, 1000.0, ripple_hz, &breaks, defaults::GRID_DENSITY);
//! let wanted = [Response::CAR_BODY_ACCELERATION, Response::BOGIE1_ACCELERATION, Response::WheelForce(0)];
//! let sweep = model.psd(&spectrum, speed, &f_hz, &wanted)?; // PEM, eqs 9 and 29
//! let sigma: Vec<f64> = sweep.psds.iter().map(|p| p.std()).collect();
//! assert!((sigma[0] - 0.1123).abs() < 5e-5); // car body, m/s²
//! assert!((sigma[1] - 0.4071).abs() < 5e-5); // bogie 1, m/s²
//! assert!((sigma[2] - 19357.0).abs() < 1.0); // wheel 1 – rail force, N
//! assert!(sweep.fallbacks.is_empty()); // the two-dof kernel solved every frequency
//! # Ok::<(), railvib::Error>(())
//! ```
//!
//! ## Map of the crate
//! Core (no serde, toml, plotters, clap or indicatif):
//! ```text
//! periodic/  any periodic cell (eqs 10–16): cell, condense (eq. 12, S), waves (eqs 11, 13:
//!            μ, 1/μ, X, N, P_a, P_b), chain (eqs 14, 15: loaded cell, propagation), finite
//!            (the clamped finite chain, banded), kernel2 (the two-dof-interface specialisation)
//! track/     Table 2, the Euler–Bernoulli cell with n elements per span (Section 4.2); fem (the
//!            finite clamped track of the paper's verification)
//! vehicle/   Table 1, 10-dof M_v, C_v, K_v (eq. 17), linearised Hertz k_h (Section 2)
//! coupled/   the plan (which solver, and why), rail (G behind one trait: symplectic, FEM,
//!            rigid), coupling (eq. 22, once), reference (the 26×26 system, eqs 25–28),
//!            response (Transfer, Response, eq. 7), sweep (PEM over a grid, eqs 9, 29; in parallel)
//! irregularity  one-sided S_r(Ω): the paper's eq. 30, FRA 1–6, German, tabulated
//! pem        pseudo excitation for lagged coherent inputs, and the direct H* S Hᵀ (eqs 3–6)
//! stats      PSD containers, grids, σ by integration; the analysis defaults
//! indices    band σ, 1/3-octave bands, ISO 2631-1 Wk, Sperling W_z, wheel–rail force statistics
//! ```
//! Above it (feature `study`, on by default):
//! ```text
//! study/     scenario files (TOML, every key optional), runs, outputs (CSV, JSON, SVG/PNG)
//! paper/     figures (Figs 4–9) and summary (every statement of Section 6, with a verdict)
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
pub mod isa;
mod linalg;
#[cfg(feature = "study")]
pub mod paper;
mod parallel;
pub mod pem;
pub mod periodic;
pub mod profile;
pub mod scalar;
pub mod stats;
#[cfg(feature = "proptest")]
pub mod strategies;
#[cfg(feature = "study")]
pub mod study;
pub mod time;
pub mod track;
pub mod vehicle;

pub use coupled::sweep::single_threaded_blas;
pub use error::{Error, Result};
pub use scalar::{c32, c64, Field};
