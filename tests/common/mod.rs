//! Shared test helpers: tolerances per scalar type (one place, with reasons) and a macro that
//! runs a generic test for both c64 and c32.
#![allow(dead_code)]

pub mod clamped;
pub mod harmonic;
pub mod independent;
pub mod trapezoid;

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

/// The c32 coupled model (default vehicle, wheelset 1 at `offset` m) answers on the two-dof
/// kernel without a fallback at every frequency of `f_hz`, and every row of its transfer matrix
/// is within `tol` of the c64 LAPACK path's, relative to the row's largest entry.
pub fn assert_c32_kernel_rows(
    p: &railvib::track::TrackParams,
    offset: f64,
    f_hz: &[f64],
    tol: f64,
) {
    use railvib::coupled::{CoupledModel, Solver, SolverChoice, OUTPUTS};
    let v = railvib::vehicle::VehicleParams::default();
    let lapack = CoupledModel::<railvib::c64>::new(&v, p, offset)
        .unwrap()
        .with_solver(SolverChoice::Lapack)
        .unwrap();
    let m32 = CoupledModel::<railvib::c32>::new(&v, p, offset).unwrap();
    for &f in f_hz {
        let w = 2.0 * std::f64::consts::PI * f;
        let a = lapack.transfer(w).unwrap().h;
        let t = m32.transfer(w).unwrap();
        assert_eq!(
            (t.solver, t.fallback),
            (Solver::TwoDofKernel, None),
            "{f} Hz"
        );
        for r in 0..OUTPUTS {
            let scale = (0..4).map(|c| a[[r, c]].norm()).fold(0.0, f64::max);
            for c in 0..4 {
                let d = (c64_of(t.h[[r, c]]) - a[[r, c]]).norm();
                assert!(
                    d <= tol * scale,
                    "{f} Hz row {r} col {c}: {d:e} of {scale:e}"
                );
            }
        }
    }
}
