//! Strategies for physically valid inputs.
#![allow(dead_code)]

use proptest::prelude::*;

pub use railvib::strategies::{track_params, track_params_wide};

/// A frequency in Hz, log-uniform in [lo, hi].
pub fn freq_hz(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// Tolerance per scalar type.
pub fn tol<A: railvib::Field>(c64: f64, c32: f64) -> f64 {
    if railvib::scalar::eps::<A>() < 1e-10 {
        c64
    } else {
        c32
    }
}

/// A tolerance per scalar type, declared once per file with its reason.
#[derive(Debug, Clone, Copy)]
pub struct Tol {
    /// For `c64`.
    pub c64: f64,
    /// For `c32`.
    pub c32: f64,
}

impl Tol {
    /// The tolerance for the scalar type `A`.
    pub fn of<A: railvib::Field>(self) -> f64 {
        tol::<A>(self.c64, self.c32)
    }
}

/// Complex value as c64.
pub fn c64_of<A: railvib::Field>(z: A) -> railvib::c64 {
    use railvib::scalar::to_f64;
    railvib::c64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))
}

/// Complex relative difference.
pub fn crel(a: railvib::c64, b: railvib::c64) -> f64 {
    (a - b).norm() / a.norm().max(b.norm()).max(1e-300)
}

/// Runs a generic property `f::<A>(args…)` for c64 and c32 inside `proptest!`.
#[macro_export]
macro_rules! for_both {
    ($cases:expr, $name:ident, ($($arg:ident in $strat:expr),+ $(,)?)) => {
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig {
                    cases: $cases,
                    rng_seed: proptest::test_runner::RngSeed::Fixed(0x5A11_71B),
                    ..ProptestConfig::default()
                })]
                #[test]
                fn c64($($arg in $strat),+) { super::$name::<railvib::c64>($($arg),+)?; }
                #[test]
                fn c32($($arg in $strat),+) { super::$name::<railvib::c32>($($arg),+)?; }
            }
        }
    };
}

/// `ne` finite elements per span, or (a quarter of the cases) the exact span: the property
/// tests below run over both rail elements as over the rail models.
pub fn with_element(
    p: railvib::track::TrackParams,
    ne: usize,
    exact: bool,
) -> railvib::track::TrackParams {
    railvib::track::TrackParams {
        elements_per_span: if exact { 1 } else { ne },
        rail_element: if exact {
            railvib::track::RailElement::Exact
        } else {
            railvib::track::RailElement::Finite
        },
        ..p
    }
}
