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
//! The numerical core (no serde, toml, plotters, clap or indicatif):
//!
//! | module | what | paper |
//! |---|---|---|
//! | [`periodic`] | any periodic cell: condensation to S(ω) (eq. 12), its waves μ ↔ 1/μ and `P_a`, `P_b` (eqs 11, 13), the loaded chain and the receptance between two points (eqs 14, 15), cyclic reduction (no S), the clamped finite chain (the oracle), the two-dof kernel; [`periodic::single`] single precision's chain (the ill-conditioned steps in double precision, checked, or refused by `Error::Precision`) | §4.1, eqs 10–16 |
//! | [`track`] | Table 2's track and its cell with `elements_per_span` elements; [`track::rail`] the rail models (Euler–Bernoulli, Rayleigh, Timoshenko, the exact span); [`track::pattern`] patterns of unequal spans; [`track::fem`] the finite clamped track of the paper's verification; [`track::defaults`] | §4.2, §6 |
//! | [`vehicle`] | Table 1's 10-dof vehicle (eq. 17), the linearised Hertz spring; [`vehicle::defaults`]; any linear vehicle as data: [`vehicle::linear`] (validated M, C, K, contacts, outputs, static loads), [`vehicle::layouts`] (the paper's, a two-axle wagon, three-axle bogies, trains), `vehicle::spec` (from TOML, feature `serde`), [`vehicle::rigid`] (on the rigid track, W lagged inputs) | §2, §5.1 |
//! | [`coupled`] | [`coupled::CoupledModel`] and its plan (which solver, and why); [`coupled::rail`] G between the contacts (symplectic, FEM, rigid); [`coupled::points`] G between W contacts on every track and [`coupled::VehicleTrackModel`], any `LinearVehicle` (a train too) coupled on every track with PEM for W lags; the coupling (eq. 22) and the 26×26 reference (eqs 25–28); transfers and responses (eq. 7); [`coupled::sweep`] PEM over a grid (eqs 9, 29), in parallel; [`coupled::filon`] σ by Filon quadrature with error control; [`coupled::digits`] the check that a system has not lost its digits | §5, eqs 17–29 |
//! | [`pem`] | pseudo excitation for lagged coherent inputs, and the direct H* S Hᵀ | §3, eqs 3–6 |
//! | [`irregularity`] | one-sided S_r(Ω): eq. 30, FRA 1–6, German, tabulated | eq. 30 |
//! | [`stats`] | PSD containers, grids, σ; [`stats::defaults`] the analysis defaults | — |
//! | [`indices`] | band σ, 1/3-octave bands, ISO 2631-1 Wk, Sperling W_z, wheel–rail force statistics | — |
//! | [`profile`] | irregularity samples z(x) from any spectrum; Welch's PSD estimate | — |
//! | [`time`] | Newmark average acceleration; the vehicle on the finite FEM track with fixed or moving contacts, linear or Hertz contact; Monte Carlo and its exact expectation | — |
//! | [`isa`] | the per-frequency kernels' AVX2 copies, chosen at run time (bit-identical) | — |
//! | [`scalar`], [`error`] | [`Field`] (`c32`, `c64`); [`Error`] | — |
//!
//! Above it, feature `study` (on by default):
//!
//! | module | what |
//! |---|---|
//! | `study` | `study::scenario` (TOML files, every key optional), `study::keys` (which command reads which key), `study::budget` (the work a scenario asks for, bounded before anything runs), `study::run` (`railvib run`: PSDs, σ, indices, `summary.json`), `study::vehicle_data` (`railvib run` for a vehicle layout, a vehicle file or a train), `study::track` (`railvib track`), `study::sweep` (`railvib sweep`: streamed, sharded, resumable), `study::profile` (`railvib profile`), `study::simulate` (`railvib simulate`) |
//! | `paper` | `paper::figures` (Figs 4–9, CSV and SVG) and `paper::summary` (every statement of Section 6 beside railvib's result, with a verdict) |
//!
//! Feature `proptest`: `strategies`, the generators of railvib's own property tests (valid and
//! hostile tracks, vehicles, spectra, scenario files) for your suites.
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
