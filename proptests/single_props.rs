//! Single precision's coupled model over the ±90 % envelope (issue 26): on the two-dof kernel
//! within c32's tolerance of c64, or refused by `Error::Precision` naming c32; the 26×26
//! system and the track's wave split, double precision's rounded.

use crate::strategies::freq_hz;
use proptest::prelude::*;
use railvib::coupled::{CoupledModel, Solver};
use railvib::track::{RailElement, TrackParams};
use railvib::vehicle::VehicleParams;
use railvib::{c32, c64, Error};
use std::f64::consts::PI;

/// c32's tolerance against c64, each row of the transfer relative to its c64 norm: the one
/// the track's c32 path states (`drawn_props::CLAMPED_CHAIN.c32`). The kernel works in double
/// precision from the track's double-precision data; what is left of single precision is the
/// rounding of the receptances to `f32` and the coupling's solve in `c32`, measured at most
/// 3.1e-6 over a 100 000-case grid of this envelope (before the kernel read the `f64` data:
/// 5561 cases beyond 5e-3, up to 4.7).
const C32_TOLERANCE: f64 = 5e-3;

/// A track over the ±90 % envelope: spacing, EI, the three support stiffnesses (one factor)
/// and rail mass ×[0.1, 1.9]; 1–4 Euler–Bernoulli elements or the exact span (0); ν in
/// [0.05, 0.2].
fn wide_kernel_track() -> impl Strategy<Value = TrackParams> {
    (
        0.1..1.9f64,
        0.1..1.9f64,
        0.1..1.9f64,
        0.1..1.9f64,
        0usize..5,
        0.05..0.2f64,
    )
        .prop_map(|(fs, fe, fk, fm, ne, nu)| {
            let d = TrackParams::default();
            TrackParams {
                sleeper_spacing: d.sleeper_spacing * fs,
                rail_bending_stiffness: d.rail_bending_stiffness * fe,
                railpad_stiffness: d.railpad_stiffness * fk,
                ballast_stiffness: d.ballast_stiffness * fk,
                subgrade_stiffness: d.subgrade_stiffness * fk,
                rail_mass_per_length: d.rail_mass_per_length * fm,
                elements_per_span: ne.max(1),
                rail_element: if ne == 0 {
                    RailElement::Exact
                } else {
                    RailElement::Finite
                },
                loss_angle: nu,
                ..d
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x0C32_0026),
        ..ProptestConfig::default()
    })]
    /// The coupled transfer on the two-dof kernel (the c32 model's plan), c32 against c64 at a
    /// drawn first-wheel offset and frequency in 1–3000 Hz: within [`C32_TOLERANCE`] or
    /// refused by `Error::Precision` naming c32.
    #[test]
    fn coupled_transfer_on_the_kernel(p in wide_kernel_track(), off in 0.0..1.0f64, f in freq_hz(1.0, 3000.0)) {
        let v = VehicleParams::default();
        let x = off * p.sleeper_spacing;
        let m64 = CoupledModel::<c64>::new(&v, &p, x).unwrap();
        let m32 = CoupledModel::<c32>::new(&v, &p, x).unwrap();
        prop_assert!(matches!(m32.plan().solver(), Solver::TwoDofKernel), "{:?}", m32.plan());
        let w = 2.0 * PI * f;
        let t64 = m64.transfer(w).unwrap();
        match m32.transfer(w) {
            Ok(t32) => {
                for r in 0..t64.h.nrows() {
                    let norm = t64.h.row(r).iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                    let d = (0..4)
                        .map(|k| {
                            let z = t32.h[[r, k]];
                            (c64::new(z.re as f64, z.im as f64) - t64.h[[r, k]]).norm_sqr()
                        })
                        .sum::<f64>()
                        .sqrt();
                    prop_assert!(
                        d <= C32_TOLERANCE * norm,
                        "row {r}: {:e} off at {f} Hz, {p:?}",
                        d / norm
                    );
                }
            }
            Err(Error::Precision { scalar, .. }) => prop_assert_eq!(scalar, "c32"),
            Err(e) => return Err(TestCaseError::fail(format!("{e} at {f} Hz, {p:?}"))),
        }
    }

    /// The paper's 26×26 system (`transfer_26`) and the track's wave split (`waves`) in c32 are
    /// double precision's rounded: each transfer row, and `P_a`, `P_b` and μ (Frobenius), within
    /// [`ROUNDED`] of c64's, at the frequency c32 is given (`f32`) for the split.
    #[test]
    fn the_26_dof_system_and_the_split_are_rounded(p in wide_kernel_track(), off in 0.0..1.0f64, f in freq_hz(1.0, 3000.0)) {
        let v = VehicleParams::default();
        let x = off * p.sleeper_spacing;
        let w = 2.0 * PI * f;
        let t64 = CoupledModel::<c64>::new(&v, &p, x).unwrap().transfer_26(w).unwrap();
        let t32 = CoupledModel::<c32>::new(&v, &p, x).unwrap().transfer_26(w).unwrap();
        for r in 0..t64.h.nrows() {
            let e = relative(t32.h.row(r).iter(), t64.h.row(r).iter());
            prop_assert!(e <= ROUNDED, "transfer_26 row {r}: {e:e} off at {f} Hz, {p:?}");
        }
        let w32 = railvib::track::Track::<c32>::new(&p).unwrap().cell().waves(w as f32).unwrap();
        let w64 = railvib::track::Track::<c64>::new(&p).unwrap().cell().waves(w as f32 as f64).unwrap();
        for (name, e) in [
            ("P_a", relative(w32.pa().iter(), w64.pa().iter())),
            ("P_b", relative(w32.pb().iter(), w64.pb().iter())),
            ("mu", relative(w32.mu().iter(), w64.mu().iter())),
        ] {
            prop_assert!(e <= ROUNDED, "{name}: {e:e} off at {f} Hz, {p:?}");
        }
    }
}

/// An accurate answer rounded to `f32`: each entry within ε = 6e-8 of itself, so within 6e-8
/// of the whole (Frobenius); 1e-6 leaves a factor 16 (measured: 6.0e-8 for `transfer_26` over
/// 80 000 cases of the envelope, 1.4e-6 for the split when c64 is taken at the f64 frequency
/// rather than at c32's `f32` one).
const ROUNDED: f64 = 1e-6;

/// `‖a − b‖ / ‖b‖` (Euclidean over the entries) of c32 values against c64 ones.
fn relative<'a>(a: impl Iterator<Item = &'a c32>, b: impl Iterator<Item = &'a c64>) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (a, b) in a.zip(b) {
        num += (c64::new(a.re as f64, a.im as f64) - b).norm_sqr();
        den += b.norm_sqr();
    }
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        num.sqrt()
    }
}
