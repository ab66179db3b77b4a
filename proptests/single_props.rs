//! Single precision's coupled model on the two-dof kernel over the ±90 % envelope (issue 26):
//! within c32's tolerance of c64, or refused by `Error::Precision` naming c32.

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
}
