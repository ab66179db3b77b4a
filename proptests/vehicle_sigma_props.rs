//! σ of random linear vehicles (the drawn vehicles of `vehicle_data_props`: 1–8 contacts on
//! random dofs at random distances, at random positions as in `vehicle_track_props`) on random
//! symplectic tracks (±50 % of Table 2, ν in [0, 0.5], 1–3 elements per span), by
//! `coupled::filon::variances_of`, against the trapezoid of tests/common/trapezoid.rs of
//! `VehicleTrackModel::psd` (no code shared with the quadrature), where that oracle converged
//! on its own: the quadrature converged, its σ within the tolerance of the oracle's, and its
//! error estimate at least its actual error (with the oracle's own error).

use crate::trapezoid::{peaks, trapezoid, Fineness};
use crate::vehicle_data_props::vehicle;
use crate::vehicle_track_props::{positions, track};
use proptest::prelude::*;
use railvib::c64;
use railvib::coupled::filon::{self, Accuracy, BandVariance, VehicleResponse};
use railvib::coupled::{SolverChoice, VehicleTrackModel};
use railvib::irregularity::PaperComposite;
use railvib::strategies::track_params;

// Tolerances of this file, each with its reason.
/// The relative tolerance on σ asked of the quadrature: 1e-5, ten times the default, so that
/// the oracle (a tenth of it on the variance) converges on a grid of some 1e4 points per case.
const TOLERANCE: f64 = 1e-5;
/// Two converged trapezoids (N and 2N intervals) differ beyond their Romberg corrections by
/// the rounding of their sums: allowed 1e-12 relative (measured 3.5e-15 in
/// tests/vehicle_sigma.rs).
const SUM_ROUNDING: f64 = 1e-12;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x28_5163),
        ..ProptestConfig::default()
    })]

    /// Every response (outputs, contact forces, rail under the contacts) over a random band
    /// within 1–40 Hz at a random speed.
    #[test]
    fn quadrature_equals_a_converged_trapezoid(
        d in vehicle(),
        p in track_params(),
        ne in 1usize..4,
        pool in prop::collection::vec(-1.0f64..1.0, 8),
        f0 in 1.0f64..10.0,
        ratio in 1.5f64..4.0,
        speed in 10.0f64..60.0,
    ) {
        let v = &d.vehicle;
        let x = positions(&pool, v.wheels());
        prop_assume!(x.is_some());
        let x = x.unwrap_or_default();
        let model = VehicleTrackModel::<c64>::symplectic(v, &track(p, ne), &x)
            .unwrap()
            .with_solver(SolverChoice::Lapack)
            .unwrap();
        let band = (f0, f0 * ratio);
        let sp = PaperComposite::new();
        let dmax = v.contacts().iter().map(|c| c.distance).fold(0.0, f64::max);
        let fine = Fineness {
            rho: 5e-4,
            delta: speed / dmax.max(1.0) / 40.0,
            peaks: peaks(v),
            per_peak: 200.0,
        };
        let psds = |f: &[f64]| -> Vec<Vec<f64>> {
            model.psd(&sp, speed, f).unwrap().into_iter().map(|p| p.values).collect()
        };
        let coarse = trapezoid(&sp, speed, band, &fine, 0.5, &psds);
        let oracle = trapezoid(&sp, speed, band, &fine, 1.0, &psds);
        // the oracle converged on its own: a tenth of the tolerance, and its two grids agree
        let converged = coarse.iter().zip(&oracle).all(|(&(a, ea), &(b, eb))| {
            eb <= 0.2 * TOLERANCE * b && (a - b).abs() <= ea + eb + SUM_ROUNDING * b
        });
        prop_assume!(converged);
        let (n, w) = (v.outputs().len(), v.wheels());
        let responses: Vec<VehicleResponse> = (0..n)
            .map(VehicleResponse::Output)
            .chain((0..w).map(VehicleResponse::ContactForce))
            .chain((0..w).map(VehicleResponse::RailDisplacement))
            .collect();
        let bands: Vec<_> = responses.iter().map(|&r| BandVariance::new(r, band.0, band.1)).collect();
        let accuracy = Accuracy { tolerance: TOLERANCE, ..Accuracy::default() };
        let q = filon::variances_of(&model, &sp, speed, &bands, &accuracy, false).unwrap();
        prop_assert!(q.converged, "did not converge in {} solves", q.solves);
        let mut worst = 0.0f64;
        for (k, (&(want, err), (&got, &est))) in oracle.iter().zip(q.values.iter().zip(&q.errors)).enumerate() {
            let name = responses[k].name(v);
            prop_assert!(
                (got - want).abs() <= est + err,
                "{}: error {:e} beyond the estimate {:e} (oracle's {:e})", name, (got - want).abs(), est, err
            );
            let rel = (got.sqrt() / want.sqrt() - 1.0).abs();
            prop_assert!(rel <= TOLERANCE, "{}: sigma {:e} vs {:e}: {:e}", name, got.sqrt(), want.sqrt(), rel);
            worst = worst.max(rel);
        }
        eprintln!(
            "W = {w}, {} responses, {:.1}-{:.1} Hz: {} solves, worst sigma error {worst:.1e}",
            responses.len(), band.0, band.1, q.solves
        );
    }
}
