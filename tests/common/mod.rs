//! Shared test helpers: tolerances per scalar type (one place, with reasons) and a macro that
//! runs a generic test for both c64 and c32.
#![allow(dead_code)]

pub mod independent;

use railvib::scalar::eps;
use railvib::Field;

/// Picks the tolerance for the scalar type: `c64` when its epsilon is that of f64, else `c32`.
pub fn tol<A: Field>(c64: f64, c32: f64) -> f64 {
    if eps::<A>() < 1e-10 {
        c64
    } else {
        c32
    }
}

/// A tolerance per scalar type, declared once per test file with its reason.
#[derive(Debug, Clone, Copy)]
pub struct Tol {
    /// For `c64`.
    pub c64: f64,
    /// For `c32`.
    pub c32: f64,
}

impl Tol {
    /// The tolerance for the scalar type `A`.
    pub fn of<A: Field>(self) -> f64 {
        tol::<A>(self.c64, self.c32)
    }
}

/// Relative difference |a − b| / max(|a|, |b|, tiny).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// Complex relative difference.
pub fn crel(a: railvib::c64, b: railvib::c64) -> f64 {
    (a - b).norm() / a.norm().max(b.norm()).max(1e-300)
}

/// Converts any field value to c64.
pub fn c64_of<A: Field>(z: A) -> railvib::c64 {
    use railvib::scalar::to_f64;
    railvib::c64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()))
}

/// Runs a generic test function `f::<A>()` as two tests, `c64` and `c32`.
#[macro_export]
macro_rules! both {
    ($name:ident) => {
        mod $name {
            #[test]
            fn c64() {
                super::$name::<railvib::c64>()
            }
            #[test]
            fn c32() {
                super::$name::<railvib::c32>()
            }
        }
    };
}
