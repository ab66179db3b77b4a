//! What a Monte Carlo run estimates (issue: Monte Carlo that knows its bias): the Newmark
//! recurrence's own transfer function, checked against the time domain step by step, and the
//! run's expectation on the profile's lines, checked against an independent line sum.

use railvib::c64;
use railvib::coupled::{CoupledModel, TrackModel};
use railvib::time::{newmark_frequency, newmark_step, FixedContact, NewmarkSystem, State};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// Least-squares complex amplitude `Ŷ` of `y(t) ≈ Re(Ŷ e^{iωt})` over whole periods.
fn amplitude(y: &[(f64, f64)], w: f64) -> c64 {
    let (mut a, mut b) = (0.0, 0.0);
    for &(t, v) in y {
        a += v * (w * t).cos();
        b += v * (w * t).sin();
    }
    let n = y.len() as f64;
    c64::new(2.0 * a / n, -2.0 * b / n)
}

/// The fixed-contact recurrence driven by `r_j(t_n) = sin ω t_n` at 16 steps a period (the
/// default step at the band's top) settles to the frequency-domain transfer of the same finite
/// track at the warped frequency `ω̃ = (2/h) tan(ωh/2)`, accelerations scaled by `ω̃²`: the
/// Newmark recurrence's transfer function, exactly. Against `ω` itself the same comparison is
/// off by the integrator's dispersion (percent here). Car-body and bogie-1 accelerations and the
/// four wheelset forces at 3, 30 and 81 Hz; 30 m margins on both sides. Tolerance 1e-6: what the
/// transient left after the settling time and the least-squares fit over whole periods leave
/// (the fit's leakage from a transient decaying over > 50 periods).
#[test]
fn the_recurrence_responds_at_the_warped_frequency() {
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let model = CoupledModel::<c64>::new(&v, &track, 0.27)
        .unwrap()
        .with_track_model(TrackModel::Fem { margin: 30.0 })
        .unwrap();
    for (f, j) in [(3.0, 0usize), (30.0, 2), (81.0, 1)] {
        let w = 2.0 * PI * f;
        let h = 1.0 / (f * 16.0);
        let sys = FixedContact::new(&v, &track, 0.27, 30.0, 100.0 / 3.6, h).unwrap();
        let mut st = State::rest(sys.len());
        let settle = (30.0 * f).ceil() / f + 20.0;
        let steps = ((settle + 20.0 / f.min(10.0)) * f).round() as usize * 16;
        let mut hist: Vec<(f64, [f64; 6])> = Vec::new();
        for n in 1..=steps {
            let t = n as f64 * h;
            let mut r = [0.0; 4];
            r[j] = (w * t).sin();
            newmark_step(&sys, &mut st, &sys.load(&r));
            if t > settle {
                let o = sys.responses(&st, &r);
                let fw = o.wheelset_force;
                hist.push((
                    t,
                    [
                        o.vehicle_acceleration[0],
                        o.vehicle_acceleration[2],
                        fw[0],
                        fw[1],
                        fw[2],
                        fw[3],
                    ],
                ));
            }
        }
        let wt = newmark_frequency(w, h);
        let expect_at = |om: f64| {
            let hf = model.transfer(om).unwrap().h;
            [
                -om * om * hf[[0, j]],
                -om * om * hf[[2, j]],
                hf[[FixedContact::force_row(0), j]],
                hf[[FixedContact::force_row(1), j]],
                hf[[FixedContact::force_row(2), j]],
                hf[[FixedContact::force_row(3), j]],
            ]
        };
        let (warped, plain) = (expect_at(wt), expect_at(w));
        let mut worst_plain: f64 = 0.0;
        for k in 0..6 {
            let series: Vec<(f64, f64)> = hist.iter().map(|(t, y)| (*t, y[k])).collect();
            let got = amplitude(&series, w);
            let e = warped[k] * c64::new(0.0, -1.0);
            let rel = (got - e).norm() / e.norm();
            assert!(
                rel < 1e-6,
                "{f} Hz, wheel {j}, output {k}: {got} vs {e} ({rel:e})"
            );
            let p = plain[k] * c64::new(0.0, -1.0);
            worst_plain = worst_plain.max((got - p).norm() / p.norm());
        }
        // the dispersion is visible against the unwarped transfer
        assert!(worst_plain > 1e-3, "{f} Hz: {worst_plain:e}");
    }
}
