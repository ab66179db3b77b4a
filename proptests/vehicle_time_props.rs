//! Random linear vehicles in the time domain (issue 28, fourth stage): the drawn vehicles of
//! `vehicle_data_props` with 1–6 contacts, their damping raised by `20 M` (every vehicle mode
//! then decays at least as `e^{−10 t}`, so that the transient from rest is gone after the
//! settling time), on the fixed-contact FEM track (Table 2, viscous damping, 1–3 elements per
//! span): driven by `r_j = sin ωt` under one contact, the time domain's steady state is the
//! frequency-domain transfer of `VehicleTrackModel::fem` on the same track at the warped
//! frequency `ω̃ = (2/h) tan(ωh/2)` (the Newmark recurrence's own transfer function), for
//! every named output and contact force.
//!
//! 8 cases (each steps some 10⁴ steps of a coupled system of ~10³ unknowns): the count is the
//! cost's, the fixed seed makes it reproducible.

use crate::strategies::*;
use crate::vehicle_data_props::vehicle;
use proptest::prelude::*;
use railvib::c64;
use railvib::coupled::VehicleTrackModel;
use railvib::time::{newmark_frequency, newmark_step, FixedContact, NewmarkSystem, State};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::{LinearVehicle, StaticLoads};
use std::f64::consts::PI;

/// The steady state against the warped transfer, relative to the series' own amplitude plus
/// 1e-6 of the largest of its kind (motions, forces; a series that nearly cancels has no
/// relative error of its own): the transient's residue after 2 s at `e^{−10 t}` (2e-9) and the
/// least-squares fit over whole periods, with room for the track's own slowest modes.
const STEADY: f64 = 1e-5;

/// `v` with its damping raised by `alpha M` (1/s).
fn damped(v: &LinearVehicle, alpha: f64) -> LinearVehicle {
    LinearVehicle::new(
        v.mass().clone(),
        v.damping() + &(v.mass() * alpha),
        v.stiffness().clone(),
        v.contacts().to_vec(),
        v.outputs().to_vec(),
        StaticLoads::Given(v.static_loads().to_vec()),
    )
    .expect("a damped valid vehicle is valid")
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 8,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x28_7140),
        ..ProptestConfig::default()
    })]

    /// The harmonic steady state of a random vehicle with 1–6 contacts equals the
    /// frequency-domain transfer at the warped frequency.
    #[test]
    fn any_vehicles_steady_state_is_the_fem_transfer(
        d in vehicle(),
        ne in 1usize..4,
        f in freq_hz(2.0, 60.0),
        pick in 0usize..6,
        offset in 0.0f64..0.6,
    ) {
        prop_assume!(d.vehicle.wheels() <= 6);
        let v = damped(&d.vehicle, 20.0);
        let w = v.wheels();
        let j = pick % w;
        let track = TrackParams {
            damping: Damping::Viscous,
            elements_per_span: ne,
            ..TrackParams::default()
        };
        let x = v.contact_positions(offset);
        let model = VehicleTrackModel::<c64>::fem(&v, &track, &x, 20.0);
        // contacts within 1e-9 m of each other are the frequency domain's refusal
        prop_assume!(model.is_ok());
        let model = model.unwrap();
        let om = 2.0 * PI * f;
        let h = 1.0 / (f * 100.0);
        let sys = FixedContact::from_vehicle(&v, &track, &x, 20.0, 100.0 / 3.6, h).unwrap();
        let settle = ((2.0 * f).ceil() / f / h).round() as usize;
        let steps = settle + 500;
        let mut st = State::rest(sys.len());
        let mut r = vec![0.0; w];
        let q = v.outputs().len() + w;
        let (mut a, mut b) = (vec![0.0; q], vec![0.0; q]);
        for n in 1..=steps {
            let t = n as f64 * h;
            r[j] = (om * t).sin();
            newmark_step(&sys, &mut st, &sys.load(&r));
            if n > settle {
                let o = sys.responses(&st, &r);
                for (k, y) in o.outputs.iter().chain(&o.wheelset_force).enumerate() {
                    a[k] += y * (om * t).cos();
                    b[k] += y * (om * t).sin();
                }
            }
        }
        let m = (steps - settle) as f64;
        let got: Vec<c64> = (0..q).map(|k| c64::new(2.0 * a[k] / m, -2.0 * b[k] / m)).collect();
        let tr = model.transfer(newmark_frequency(om, h)).unwrap();
        let want: Vec<c64> = (0..tr.outputs.nrows())
            .map(|k| tr.outputs[[k, j]])
            .chain((0..w).map(|i| tr.forces[[i, j]]))
            .map(|z| z * c64::new(0.0, -1.0))
            .collect();
        let unit = |k: usize| if k < v.outputs().len() { v.outputs()[k].unit.clone() } else { "N".into() };
        for k in 0..q {
            let kind = (0..q)
                .filter(|&i| unit(i) == unit(k))
                .map(|i| want[i].norm())
                .fold(0.0, f64::max);
            let err = (got[k] - want[k]).norm();
            prop_assert!(
                err <= STEADY * (want[k].norm() + 1e-6 * kind),
                "{} Hz, contact {} of {}, series {}: {} vs {} ({:e} relative)",
                f, j, w, k, got[k], want[k], err / want[k].norm()
            );
        }
    }
}
