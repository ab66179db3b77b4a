//! Property tests of the physics, for c64 and c32 (each with its own tolerance).
//!
//! Inputs are generated valid by construction: every track parameter within ±50 % of Table 2,
//! ν in [0, 0.5] including exactly 0, frequencies log-uniform in 0.1–3000 Hz.

// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/clamped.rs"]
mod clamped;
mod drawn_props;
mod extremes_props;
mod fast_props;
#[path = "../tests/common/harmonic.rs"]
mod harmonic;
#[path = "../tests/common/independent.rs"]
mod independent;
mod pem_props;
mod quadrature_count_props;
mod robust_props;
mod rules;
mod single_props;
mod strategies;
mod sweep_validation_props;
mod track_props;
#[path = "../tests/common/trapezoid.rs"]
mod trapezoid;
mod vehicle_data_props;
mod vehicle_sigma_props;
mod vehicle_time_props;
mod vehicle_track_props;
