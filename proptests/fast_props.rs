//! The allocation-free fast path against the general LAPACK path (its oracle).

use crate::for_both;
use crate::strategies::*;
use proptest::prelude::*;
use railvib::coupled::{CoupledModel, OUTPUTS};
use railvib::coupled::{Solver, SolverChoice};
use railvib::vehicle::VehicleParams;
use railvib::Field;
use std::f64::consts::PI;

// Tolerances of this file, (c64, c32), each with its reason.
/// Fast path against the general path in c64, relative to each row: both backward stable;
/// measured 1.1e-10 in c64 (the car-body row at 2.9 kHz, ten decades below its low-frequency
/// size); in c32 the vehicle block cancels ~1e3 at low frequency.
const FAST_GENERAL: Tol = Tol {
    c64: 1e-9,
    c32: 2e-2,
};
/// The same with the exact span: it carries the near field's evanescent wave exactly
/// (|μ_min| down to 3e-3 at 2 kHz, against 4e-2 with one finite element), so that κ(S) ~
/// |μ_min|⁻² is some 200 times larger and both paths, which form S, keep fewer digits. c64:
/// measured 8e-11 over 750 random exact-span cases, and 2.6e-8 on the worst case found (a soft
/// 0.81 m Rayleigh span, ν = 0, 2.16 kHz: there the rail receptance of each path is 1e-9 from
/// a cyclic reduction at ν = 1e-10, which forms no S, and the coupled rows, near an undamped
/// track resonance, amplify it twenty times; since `P_b` comes from `S⁻¹` 3.8e-11 over 2048
/// cases of another seed); asserted 1e-7. c32 (against c64): while the kernel's waves were f32,
/// the span's `D(ω)` was rounded to f32 before it joined the sleeper's blocks, and near a
/// resonance of the clamped span its entries are 1e3 times theirs and cancel: 5.5e-2 over 3000
/// cases (2.9 kHz, ν = 0.026, a car-body row; in c64 the same case is the hardest too, 5e-10);
/// with the kernel in f64, 3.5e-4 over 2048; asserted 1e-1, for the c32 LAPACK path the model
/// falls back to.
const FAST_GENERAL_EXACT: Tol = Tol {
    c64: 1e-7,
    c32: 1e-1,
};

/// Every output row of the transfer matrix agrees with the general path **in c64**, relative
/// to the row's size, over random tracks (±50 % of Table 2, ν in [0, 0.5] with exact zeros,
/// the three rail models), 1–4 elements per span, random wheel offsets and frequencies 0.1–3000 Hz (the exact span: [`fast_equals_general_exact`]). c64: both paths are
/// backward stable on matrices with |μ|⁻¹ up to ~1e2; measured worst 1.1e-10 (the car-body row
/// at 2.9 kHz, ten decades below its low-frequency size, where the two paths' different orders
/// of elimination differ in the last digits of the row's terms); asserted 1e-9. c32: the
/// c32 model against the c64 general path, 2e-2 (the vehicle block cancels ~1e3 at low
/// frequency); the kernel itself works in f64 for every scalar, so what is measured is the c32
/// vehicle and coupling (2.7e-3 over 2048 cases; with the kernel's waves in f32 it was 8.2e-3
/// over 2000, and 0.16 on one case). The oracle is the c64 path for both scalars because the
/// c32 general path is itself the less accurate of the two c32 paths: on one case (0.80 m
/// spans, 3 elements, 2.9 kHz) the then-f32 kernel was 1.4e-2 from c64 and the c32 LAPACK path
/// 5.2e-2, by an amount that depends on which OpenBLAS kernels the CPU selects.
fn fast_equals_general<A: Field>(
    p: railvib::track::TrackParams,
    ne: usize,
    off: f64,
    f: f64,
) -> Result<(), TestCaseError> {
    fast_against_general::<A>(with_element(p, ne, false), off, f)
}
for_both!(256, fast_equals_general, (p in track_params(), ne in 1usize..5, off in 0.0..1.0f64, f in freq_hz(0.1, 3000.0)));

/// [`fast_equals_general`] with the exact span (`rail_element = "exact"`), which the kernel
/// takes since it adds the span's `D(ω)`, shape functions and clamped response per frequency.
/// In c32 a refusal (a typed `Singular` from the kernel and from LAPACK, where κ(S) ε₃₂ is
/// near 1e-2) is an accepted outcome; in c64 the kernel must answer.
fn fast_equals_general_exact<A: Field>(
    p: railvib::track::TrackParams,
    off: f64,
    f: f64,
) -> Result<(), TestCaseError> {
    fast_against_general::<A>(with_element(p, 1, true), off, f)
}
for_both!(256, fast_equals_general_exact, (p in track_params(), off in 0.0..1.0f64, f in freq_hz(0.1, 3000.0)));

fn fast_against_general<A: Field>(
    p: railvib::track::TrackParams,
    off: f64,
    f: f64,
) -> Result<(), TestCaseError> {
    let exact = p.rail_element == railvib::track::RailElement::Exact;
    let ne = p.elements_per_span;
    let m = CoupledModel::<A>::new(&VehicleParams::default(), &p, off * p.sleeper_spacing).unwrap();
    let lapack =
        CoupledModel::<railvib::c64>::new(&VehicleParams::default(), &p, off * p.sleeper_spacing)
            .unwrap()
            .with_solver(SolverChoice::Lapack)
            .unwrap();
    prop_assert_eq!(m.plan().solver(), Solver::TwoDofKernel);
    let w = 2.0 * PI * f;
    let a = lapack.transfer(w).unwrap();
    prop_assert_eq!(a.solver, Solver::Lapack);
    // In c64 the fast path never declines on these inputs; in c32 it may decline where a
    // 2×2 basis block is singular to working precision, and then falls back to the general
    // path, which the transfer reports.
    let t = match m.transfer(w) {
        Ok(t) => t,
        // with the exact span, c32 may refuse (kernel and LAPACK both): a typed error
        Err(railvib::Error::Singular { .. }) if exact && railvib::scalar::eps::<A>() > 1e-10 => {
            return Ok(())
        }
        Err(e) => return Err(TestCaseError::fail(format!("{f} Hz: {e}"))),
    };
    if railvib::scalar::eps::<A>() < 1e-10 {
        prop_assert!(
            t.fallback.is_none() && t.solver == Solver::TwoDofKernel,
            "c64 fast path declined at {f} Hz: {:?}",
            t.fallback
        );
    }
    prop_assert_eq!(t.fallback.is_some(), t.solver == Solver::Lapack);
    let b = t.h;
    for r in 0..OUTPUTS {
        let scale = (0..4)
            .map(|c| c64_of(a.h[[r, c]]).norm())
            .fold(1e-300, f64::max);
        for c in 0..4 {
            let d = (c64_of(a.h[[r, c]]) - c64_of(b[[r, c]])).norm();
            prop_assert!(
                d < if exact {
                    FAST_GENERAL_EXACT
                } else {
                    FAST_GENERAL
                }
                .of::<A>()
                    * scale,
                "row {r} col {c} at {f} Hz, ne {ne}: {d:e} of {scale:e}"
            );
        }
    }
    Ok(())
}
