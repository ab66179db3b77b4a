//! Criterion benchmarks of σ by the adaptive Filon quadrature (issue 28, third stage), c64,
//! one core, 100 km/h under the paper's composite spectrum, default accuracy: every response
//! of the paper's `CoupledModel` (0.5–1000 Hz), the same 16 responses of the paper's vehicle
//! as data through `variances_of` and through `CoupledModel`, and every response (outputs,
//! contact forces, rail) of a train of 8 paper cars (32 wheelsets, couplers) over
//! 0.5–300 Hz. Run with `cargo bench -p railvib-benches --bench vehicle_sigma`.
use criterion::{criterion_group, criterion_main, Criterion};
use railvib::c64;
use railvib::coupled::filon::{self, Accuracy, BandVariance, VehicleResponse};
use railvib::coupled::{CoupledModel, Response, VehicleTrackModel};
use railvib::irregularity::PaperComposite;
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{self, Coupler, TrainCar};
use railvib::vehicle::{LinearVehicle, VehicleParams};
use std::hint::black_box;

const SPEED: f64 = 100.0 / 3.6;

/// Every response of a `VehicleTrackModel`: outputs, contact forces, rail.
fn every(v: &LinearVehicle, band: (f64, f64)) -> Vec<BandVariance<VehicleResponse>> {
    let (n, w) = (v.outputs().len(), v.wheels());
    (0..n)
        .map(VehicleResponse::Output)
        .chain((0..w).map(VehicleResponse::ContactForce))
        .chain((0..w).map(VehicleResponse::RailDisplacement))
        .map(|r| BandVariance::new(r, band.0, band.1))
        .collect()
}

fn train() -> LinearVehicle {
    let car = layouts::paper(&VehicleParams::default())
        .unwrap()
        .with_body_ends(layouts::body_ends(0, 12.5))
        .unwrap();
    let cars: Vec<TrainCar> = (0..8)
        .map(|k| TrainCar {
            vehicle: car.clone(),
            offset: 25.0 * k as f64,
        })
        .collect();
    let coupler = Coupler {
        stiffness: 5e6,
        damping: 5e4,
    };
    layouts::train(&cars, Some(coupler)).unwrap()
}

fn sigma(c: &mut Criterion) {
    railvib::single_threaded_blas();
    let p = VehicleParams::default();
    let t = TrackParams::default();
    let x0 = 0.5 * t.sleeper_spacing;
    let sp = PaperComposite::new();
    let acc = Accuracy::default();
    let band = (0.5, 1000.0);
    let cm = CoupledModel::<c64>::new(&p, &t, x0).unwrap();
    let mut all: Vec<BandVariance> = Vec::new();
    for i in 0..10 {
        all.push(BandVariance::new(Response::Displacement(i), band.0, band.1));
        all.push(BandVariance::new(Response::Velocity(i), band.0, band.1));
        all.push(BandVariance::new(Response::Acceleration(i), band.0, band.1));
    }
    for j in 0..4 {
        all.push(BandVariance::new(
            Response::WheelsetForce(j),
            band.0,
            band.1,
        ));
        all.push(BandVariance::new(Response::WheelForce(j), band.0, band.1));
        all.push(BandVariance::new(
            Response::RailDisplacement(j),
            band.0,
            band.1,
        ));
    }
    let v = layouts::paper(&p).unwrap();
    let vt = VehicleTrackModel::<c64>::symplectic(&v, &t, &v.contact_positions(x0)).unwrap();
    let as_data = every(&v, band);
    // the same 16 responses of CoupledModel
    let mut same: Vec<BandVariance> = [0, 1, 2, 4]
        .map(|i| BandVariance::new(Response::Acceleration(i), band.0, band.1))
        .to_vec();
    same.extend((0..4).map(|j| BandVariance::new(Response::WheelForce(j), band.0, band.1)));
    same.extend((0..4).map(|j| BandVariance::new(Response::WheelsetForce(j), band.0, band.1)));
    same.extend((0..4).map(|j| BandVariance::new(Response::RailDisplacement(j), band.0, band.1)));
    let mut g = c.benchmark_group("sigma_every_response_100kmh");
    g.sample_size(10);
    g.bench_function("coupled_model_paper_42", |b| {
        b.iter(|| filon::variances_to(&cm, &sp, black_box(SPEED), &all, &acc, false).unwrap())
    });
    g.bench_function("coupled_model_paper_16", |b| {
        b.iter(|| filon::variances_to(&cm, &sp, black_box(SPEED), &same, &acc, false).unwrap())
    });
    g.bench_function("paper_as_data_16", |b| {
        b.iter(|| filon::variances_of(&vt, &sp, black_box(SPEED), &as_data, &acc, false).unwrap())
    });
    let tv = train();
    let tm = VehicleTrackModel::<c64>::symplectic(&tv, &t, &tv.contact_positions(x0)).unwrap();
    let tb = every(&tv, (0.5, 300.0));
    let once = filon::variances_of(&tm, &sp, SPEED, &tb, &acc, false).unwrap();
    eprintln!(
        "train of 8 cars: {} responses, {} solves, converged {}",
        tb.len(),
        once.solves,
        once.converged
    );
    g.bench_function("train_8_cars_every_response_0.5_300hz", |b| {
        b.iter(|| filon::variances_of(&tm, &sp, black_box(SPEED), &tb, &acc, false).unwrap())
    });
    g.finish();
}

criterion_group!(benches, sigma);
criterion_main!(benches);
