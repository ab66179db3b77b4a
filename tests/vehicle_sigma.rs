//! σ of any vehicle on any track by the adaptive Filon quadrature (issue 28, third stage):
//! `coupled::filon::variances_of` on a `VehicleTrackModel`, checked against
//! - the paper's `CoupledModel` quadrature (the paper's vehicle as data, every response, two
//!   speeds): the same method on the same transfers to rounding;
//! - a trapezoid converged on its own (`tests/common/trapezoid.rs`), of PEM PSDs that share no
//!   code with the quadrature (`VehicleTrackModel::psd`, the sum `|Σ_j H_rj e^{−iω t_j}|² S̃`,
//!   not the lag-separated form; on the rigid track the wagon's closed form of
//!   `tests/vehicle_data.rs` written out here);
//! - the pole breaks of the paper's `Vehicle`.

use railvib::c64;
use railvib::coupled::filon::{self, Accuracy, BandVariance, VehicleResponse};
use railvib::coupled::{CoupledModel, Response, VehicleTrackModel};
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{self, ThreeAxleBogieParams, TrainCar, TwoAxleWagonParams};
use railvib::vehicle::{LinearVehicle, Vehicle, VehicleParams};
use std::f64::consts::PI;

use crate::common::trapezoid::{peaks, trapezoid, Fineness};

// Tolerances of this file, each with its reason.
/// The paper's vehicle as data against `CoupledModel`, σ relative: the same quadrature (same
/// panels, same refinement: the solve counts are asserted equal) on transfers that agree to
/// about 1e-12 of each row's largest entry (tests/vehicle_track.rs), so σ agrees to that.
const SAME_QUADRATURE: f64 = 1e-12;
/// The paper's vehicle as data: its pole breaks against `pole_breaks_hz(&Vehicle)`, relative
/// (the same matrices entry for entry: equal to the bit in practice).
const SAME_BREAKS: f64 = 1e-12;
/// Two converged trapezoids of the same integrand on grids of N and 2N intervals: beyond
/// their Romberg corrections they differ by the rounding of their sums (1e5 terms of one
/// sign, measured 3.5e-15 relative), allowed 1e-12 relative.
const SUM_ROUNDING: f64 = 1e-12;

/// The quadrature's σ of every response of `model` against the oracle's `(variance, error)`
/// per row (the order of `VehicleTrackModel::psd`), at `tol`: the oracle converged to a tenth
/// of the tolerance, the quadrature converged, its estimate covers its actual error (with the
/// oracle's own), and σ is within `tol` of the oracle's. Returns the largest σ error relative
/// to the tolerance.
fn compare(
    what: &str,
    model: &VehicleTrackModel<c64>,
    speed: f64,
    band: (f64, f64),
    oracle: &[(f64, f64)],
    tol: f64,
) -> f64 {
    let v = model.vehicle();
    let (n, w) = (v.outputs().len(), v.wheels());
    let responses: Vec<VehicleResponse> = (0..n)
        .map(VehicleResponse::Output)
        .chain((0..w).map(VehicleResponse::ContactForce))
        .chain((0..w).map(VehicleResponse::RailDisplacement))
        .collect();
    assert_eq!(responses.len(), oracle.len());
    let bands: Vec<_> = responses
        .iter()
        .map(|&r| BandVariance::new(r, band.0, band.1))
        .collect();
    let accuracy = Accuracy {
        tolerance: tol,
        ..Accuracy::default()
    };
    let q = filon::variances_of(
        model,
        &PaperComposite::new(),
        speed,
        &bands,
        &accuracy,
        true,
    )
    .unwrap();
    assert!(q.converged, "{what}: the quadrature did not converge");
    let mut worst = 0.0f64;
    for (k, (&(want, err), (&got, &est))) in oracle
        .iter()
        .zip(q.values.iter().zip(&q.errors))
        .enumerate()
    {
        let name = responses[k].name(v);
        if want == 0.0 {
            // the rigid track's rail: no displacement, nothing to integrate
            assert_eq!(got, 0.0, "{what} {name}");
            continue;
        }
        assert!(
            err <= 0.2 * tol * want,
            "{what} {name}: the oracle has not converged: {err:e} of {want:e}"
        );
        assert!(est <= 2.0 * tol * got, "{what} {name}");
        assert!(
            (got - want).abs() <= est + err,
            "{what} {name}: error {:e} beyond the estimate {est:e}",
            (got - want).abs()
        );
        let rel = (got.sqrt() / want.sqrt() - 1.0).abs();
        assert!(
            rel <= tol,
            "{what} {name}: sigma {:e} vs {:e}: {rel:e}",
            got.sqrt(),
            want.sqrt()
        );
        worst = worst.max(rel / tol);
    }
    eprintln!(
        "{what}: {} responses, {} solves, worst sigma error {worst:.2e} of the tolerance {tol:e}",
        responses.len(),
        q.solves
    );
    worst
}

/// The trapezoid oracle of `psds` on the grid of `fine` and on one twice as fine: both
/// converged (Romberg corrections within a tenth of the tolerance) and agreeing within their
/// corrections, which shows the grid's convergence; the finer one's `(variance, error)`.
fn converged_oracle(
    speed: f64,
    band: (f64, f64),
    fine: &Fineness,
    tol: f64,
    psds: &dyn Fn(&[f64]) -> Vec<Vec<f64>>,
) -> Vec<(f64, f64)> {
    let sp = PaperComposite::new();
    let coarse = trapezoid(&sp, speed, band, fine, 0.5, psds);
    let finer = trapezoid(&sp, speed, band, fine, 1.0, psds);
    for (r, (&(a, ea), &(b, eb))) in coarse.iter().zip(&finer).enumerate() {
        assert!(eb <= 0.2 * tol * b, "row {r}: {eb:e} of {b:e}");
        assert!(
            (a - b).abs() <= ea + eb + SUM_ROUNDING * b,
            "row {r}: the grids disagree beyond their corrections: {a:e} {b:e} ({ea:e}, {eb:e})"
        );
    }
    finer
}

/// [`converged_oracle`] of `model`'s PSDs (all rows of `VehicleTrackModel::psd`).
fn symplectic_oracle(
    model: &VehicleTrackModel<c64>,
    speed: f64,
    band: (f64, f64),
    fine: &Fineness,
    tol: f64,
) -> Vec<(f64, f64)> {
    let sp = PaperComposite::new();
    let psds = |f: &[f64]| -> Vec<Vec<f64>> {
        model
            .psd(&sp, speed, f)
            .unwrap()
            .into_iter()
            .map(|p| p.values)
            .collect()
    };
    converged_oracle(speed, band, fine, tol, &psds)
}

fn wagon() -> LinearVehicle {
    layouts::two_axle_wagon(&TwoAxleWagonParams::default()).unwrap()
}

/// Two wagons, the second's reference 14 m behind the first's: wheelsets at 0, 9, 14 and
/// 23 m, the two neighbours across the gap 5 m apart, coupled by the rail.
fn two_car_train() -> LinearVehicle {
    let cars: Vec<TrainCar> = [0.0, 14.0]
        .iter()
        .map(|&offset| TrainCar {
            vehicle: wagon(),
            offset,
        })
        .collect();
    layouts::train(&cars, None).unwrap()
}

/// The paper's vehicle as data gives the pole breaks of `pole_breaks_hz(&Vehicle)`.
#[test]
fn paper_as_data_has_the_papers_pole_breaks() {
    let p = VehicleParams::default();
    let want = filon::pole_breaks_hz(&Vehicle::new(&p).unwrap()).unwrap();
    let got = filon::vehicle_pole_breaks_hz(&layouts::paper(&p).unwrap()).unwrap();
    assert!(!want.is_empty());
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert!((a / b - 1.0).abs() <= SAME_BREAKS, "{a} vs {b}");
    }
}

/// A train of 8 paper cars (80 dofs, 32 wheelsets), with couplers and without: its breaks
/// within `max_pole_breaks(80)`, the bound for its dofs, ascending, and beyond the paper's
/// `MAX_POLE_BREAKS` (the study's bound for the paper's vehicle, not for this one); without
/// couplers each car's breaks eight times over (1e-9 relative: the eigenvalues of the
/// 160×160 state matrix against those of one car's 20×20).
#[test]
fn a_train_of_eight_cars_has_breaks_within_its_bound() {
    let p = VehicleParams::default();
    let car = layouts::paper(&p)
        .unwrap()
        .with_body_ends(layouts::body_ends(0, 12.5))
        .unwrap();
    let cars: Vec<TrainCar> = (0..8)
        .map(|k| TrainCar {
            vehicle: car.clone(),
            offset: 25.0 * k as f64,
        })
        .collect();
    let one = filon::vehicle_pole_breaks_hz(&car).unwrap();
    for coupler in [
        None,
        Some(layouts::Coupler {
            stiffness: 5e6,
            damping: 5e4,
        }),
    ] {
        let train = layouts::train(&cars, coupler).unwrap();
        let breaks = filon::vehicle_pole_breaks_hz(&train).unwrap();
        eprintln!(
            "8 cars, coupler {coupler:?}: {} breaks (one car {}, bound {}, the paper's MAX_POLE_BREAKS {})",
            breaks.len(),
            one.len(),
            filon::max_pole_breaks(train.dofs()),
            filon::MAX_POLE_BREAKS
        );
        assert!(breaks.len() <= filon::max_pole_breaks(train.dofs()));
        assert!(breaks.len() > filon::MAX_POLE_BREAKS);
        assert!(breaks.windows(2).all(|w| w[0] <= w[1]));
        if coupler.is_none() {
            assert_eq!(breaks.len(), 8 * one.len());
            for (k, a) in breaks.iter().enumerate() {
                let b = one[k / 8];
                assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
            }
        }
    }
}

/// The paper's vehicle as data through `variances_of` equals `CoupledModel`'s quadrature,
/// every response, at 100 and 20 km/h: the same solves, σ and error estimates to rounding.
#[test]
fn paper_as_data_equals_the_coupled_model_quadrature() {
    let p = VehicleParams::default();
    let t = TrackParams::default();
    let x0 = 0.5 * t.sleeper_spacing;
    let cm = CoupledModel::<c64>::new(&p, &t, x0).unwrap();
    let v = layouts::paper(&p).unwrap();
    let vt = VehicleTrackModel::<c64>::symplectic(&v, &t, &v.contact_positions(x0)).unwrap();
    let mut pairs: Vec<(Response, VehicleResponse)> = vec![
        (Response::Acceleration(0), VehicleResponse::Output(0)),
        (Response::Acceleration(1), VehicleResponse::Output(1)),
        (Response::Acceleration(2), VehicleResponse::Output(2)),
        (Response::Acceleration(4), VehicleResponse::Output(3)),
    ];
    for j in 0..4 {
        pairs.push((Response::WheelForce(j), VehicleResponse::Output(4 + j)));
        pairs.push((Response::WheelsetForce(j), VehicleResponse::ContactForce(j)));
        pairs.push((
            Response::RailDisplacement(j),
            VehicleResponse::RailDisplacement(j),
        ));
    }
    let sp = PaperComposite::new();
    let band = (0.5, 300.0);
    for kmh in [100.0, 20.0] {
        let speed = kmh / 3.6;
        let a: Vec<_> = pairs
            .iter()
            .map(|&(r, _)| BandVariance::new(r, band.0, band.1))
            .collect();
        let b: Vec<_> = pairs
            .iter()
            .map(|&(_, r)| BandVariance::new(r, band.0, band.1))
            .collect();
        let acc = Accuracy::default();
        let qa = filon::variances_to(&cm, &sp, speed, &a, &acc, true).unwrap();
        let qb = filon::variances_of(&vt, &sp, speed, &b, &acc, true).unwrap();
        assert!(qa.converged && qb.converged);
        assert_eq!(qa.solves, qb.solves, "{kmh} km/h");
        let mut worst = 0.0f64;
        for (k, (x, y)) in qa.values.iter().zip(&qb.values).enumerate() {
            let rel = (x.sqrt() / y.sqrt() - 1.0).abs();
            assert!(
                rel <= SAME_QUADRATURE,
                "{kmh} km/h {:?}: {rel:e}",
                pairs[k].0
            );
            worst = worst.max(rel);
            // the estimates: the same differences of the same rules
            let (ea, eb) = (qa.errors[k], qb.errors[k]);
            assert!(
                (ea - eb).abs() <= 1e-6 * ea.max(eb) + 1e-12 * x,
                "{ea:e} {eb:e}"
            );
        }
        eprintln!("paper as data vs CoupledModel at {kmh} km/h: sigma within {worst:.1e}");
    }
}

/// A two-axle wagon, a three-axle-bogie vehicle and a two-car train (neighbouring wheelsets
/// 5 m apart across the gap) on the symplectic track: every σ (outputs, contact forces, rail)
/// against the converged trapezoid of `VehicleTrackModel::psd`, 0.5–100 Hz at 72 km/h, at
/// the default tolerance (1e-6).
#[test]
fn vehicles_on_the_symplectic_track_against_a_converged_trapezoid() {
    let t = TrackParams::default();
    let speed = 20.0;
    let band = (0.5, 100.0);
    let tol = filon::DEFAULT_TOLERANCE;
    let three = layouts::three_axle_bogies(&ThreeAxleBogieParams::default()).unwrap();
    for (what, v) in [
        ("two-axle wagon", wagon()),
        ("three-axle bogies", three),
        ("two-car train", two_car_train()),
    ] {
        let x = v.contact_positions(0.3 * t.sleeper_spacing);
        let model = VehicleTrackModel::<c64>::symplectic(&v, &t, &x).unwrap();
        let dmax = v.contacts().iter().map(|c| c.distance).fold(0.0, f64::max);
        let fine = Fineness {
            rho: 2e-4,
            delta: speed / dmax / 40.0,
            peaks: peaks(&v),
            per_peak: 200.0,
        };
        let oracle = symplectic_oracle(&model, speed, band, &fine, tol);
        compare(what, &model, speed, band, &oracle, tol);
    }
}

/// The two-axle wagon on the rigid track, 0.5–300 Hz (its wheelsets' hop on the contact
/// springs inside) at 100 km/h: σ against the trapezoid of the closed form of
/// tests/vehicle_data.rs (`κ = k + iωc`, `d_w = κ + k_h − ω² m_w`; bounce and pitch decouple),
/// written out here, with PEM's sum `|Σ_j H_rj e^{−iω t_j}|² S̃` over its two inputs.
#[test]
fn wagon_on_the_rigid_track_against_its_closed_form() {
    let p = TwoAxleWagonParams::default();
    let v = wagon();
    let model = VehicleTrackModel::<c64>::rigid(&v);
    let speed = 100.0 / 3.6;
    let band = (0.5, 300.0);
    let tol = filon::DEFAULT_TOLERANCE;
    let (mb, jb, mw, a) = (
        p.body_mass,
        p.body_pitch_inertia,
        p.wheelset_mass,
        p.half_wheelbase,
    );
    let kh = v.contacts()[0].stiffness;
    let lags = [0.0, 2.0 * a / speed];
    let sp = PaperComposite::new();
    // rows: body bounce and pitch accelerations, per-wheel forces, contact forces, rail (0)
    let closed = |f: f64| -> [[c64; 2]; 6] {
        let w = 2.0 * PI * f;
        let kappa = c64::new(p.suspension_stiffness, w * p.suspension_damping);
        let w2 = c64::from(w * w);
        let khc = c64::from(kh);
        let dw = kappa + khc - w2 * mw;
        let g = kappa * (c64::from(1.0) - kappa / dw);
        let bz = -w2 * mb + g * 2.0;
        let bb = -w2 * jb + g * (2.0 * a * a);
        let s = [a, -a];
        // one column per unit input r_j
        let column = |j: usize| -> [c64; 6] {
            let r = [f64::from(u8::from(j == 0)), f64::from(u8::from(j == 1))];
            let zz = kappa * khc * (r[0] + r[1]) / (dw * bz);
            let beta = kappa * khc * a * (r[0] - r[1]) / (dw * bb);
            let force: Vec<c64> = (0..2)
                .map(|i| khc * (r[i] - (khc * r[i] + kappa * (zz + beta * s[i])) / dw))
                .collect();
            [
                -w2 * zz,
                -w2 * beta,
                force[0] * 0.5,
                force[1] * 0.5,
                force[0],
                force[1],
            ]
        };
        let cols = [column(0), column(1)];
        std::array::from_fn(|r| [cols[0][r], cols[1][r]])
    };
    let psds = |f: &[f64]| -> Vec<Vec<f64>> {
        let mut out: Vec<Vec<f64>> = (0..8).map(|_| Vec::with_capacity(f.len())).collect();
        for &fk in f {
            let om = 2.0 * PI * fk;
            let s = sp.temporal_psd(om, speed);
            let h = closed(fk);
            for (r, row) in h.iter().enumerate() {
                let y: c64 = row
                    .iter()
                    .zip(&lags)
                    .map(|(&hj, &tj)| hj * c64::from_polar(1.0, -om * tj))
                    .sum();
                out[r].push(y.norm_sqr() * s);
            }
            out[6].push(0.0);
            out[7].push(0.0);
        }
        out
    };
    let fine = Fineness {
        rho: 2e-4,
        delta: speed / (2.0 * a) / 40.0,
        peaks: peaks(&v),
        per_peak: 200.0,
    };
    let oracle = converged_oracle(speed, band, &fine, tol, &psds);
    compare("wagon, rigid track", &model, speed, band, &oracle, tol);
}

/// A response out of range, or a name the vehicle does not have, is refused by name with the
/// allowed range; a valid name is found.
#[test]
fn a_bad_response_is_refused_by_name() {
    let v = wagon();
    let model = VehicleTrackModel::<c64>::rigid(&v);
    let sp = PaperComposite::new();
    for (r, says) in [
        (
            VehicleResponse::Output(4),
            "output 4: out of range (allowed 0..4",
        ),
        (
            VehicleResponse::ContactForce(2),
            "contact force 2: out of range (allowed 0..2",
        ),
        (
            VehicleResponse::RailDisplacement(7),
            "rail displacement 7: out of range (allowed 0..2",
        ),
    ] {
        let e = filon::variances_of(
            &model,
            &sp,
            20.0,
            &[BandVariance::new(r, 1.0, 10.0)],
            &Accuracy::default(),
            false,
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("response") && msg.contains(says), "{msg}");
    }
    let e = VehicleResponse::named(&v, "bogie-7 bounce")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("response") && e.contains("'bogie-7 bounce'") && e.contains("car-body"),
        "{e}"
    );
    assert_eq!(
        VehicleResponse::named(&v, "contact 2 force").unwrap(),
        VehicleResponse::ContactForce(1)
    );
    assert_eq!(
        VehicleResponse::named(&v, "rail displacement at contact 1").unwrap(),
        VehicleResponse::RailDisplacement(0)
    );
    assert!(VehicleResponse::named(&v, "contact 3 force").is_err());
    let e = filon::variances_of(
        &model,
        &sp,
        -1.0,
        &[BandVariance::new(VehicleResponse::Output(0), 1.0, 10.0)],
        &Accuracy::default(),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("speed"), "{e}");
}
