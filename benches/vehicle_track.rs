//! Criterion benchmarks of a `LinearVehicle` on the symplectic track (issue 28, second
//! stage), c64, one frequency (80 Hz): the paper's vehicle as data against `CoupledModel`
//! (the fixed-size 10-dof coupling), and a train of 8 paper cars (32 wheelsets, 80 dofs)
//! with and without couplers. Run with `cargo bench -p railvib-benches --bench vehicle_track`.
use criterion::{criterion_group, criterion_main, Criterion};
use railvib::c64;
use railvib::coupled::{CoupledModel, SolverChoice, VehicleTrackModel};
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{self, Coupler, TrainCar};
use railvib::vehicle::{LinearVehicle, VehicleParams};
use std::f64::consts::PI;
use std::hint::black_box;

const OMEGA: f64 = 2.0 * PI * 80.0;

/// 8 paper cars 25 m apart (reference to reference), with couplers between the body ends
/// (12.5 m from each centre) or without.
fn train(coupled: bool) -> LinearVehicle {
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
    let coupler = coupled.then_some(Coupler {
        stiffness: 5e6,
        damping: 5e4,
    });
    layouts::train(&cars, coupler).unwrap()
}

fn paper_as_data(c: &mut Criterion) {
    railvib::single_threaded_blas();
    let p = VehicleParams::default();
    let t = TrackParams::default();
    let x0 = 0.5 * t.sleeper_spacing;
    let cm = CoupledModel::<c64>::new(&p, &t, x0).unwrap();
    let v = layouts::paper(&p).unwrap();
    let x = v.contact_positions(x0);
    let kernel = VehicleTrackModel::<c64>::symplectic(&v, &t, &x).unwrap();
    let general = kernel.clone().with_solver(SolverChoice::Lapack).unwrap();
    let pseudo: Vec<c64> = (0..4).map(|j| c64::from_polar(1e-3, j as f64)).collect();
    let mut g = c.benchmark_group("vehicle_track_transfer");
    g.bench_function("coupled_model_paper", |b| {
        b.iter(|| cm.transfer(black_box(OMEGA)).unwrap())
    });
    g.bench_function("paper_as_data_kernel", |b| {
        b.iter(|| kernel.transfer(black_box(OMEGA)).unwrap())
    });
    g.bench_function("paper_as_data_general", |b| {
        b.iter(|| general.transfer(black_box(OMEGA)).unwrap())
    });
    g.bench_function("paper_as_data_kernel_pseudo_response", |b| {
        b.iter(|| kernel.pseudo_response(black_box(OMEGA), &pseudo).unwrap())
    });
    for (name, coupled) in [("train_8_cars", false), ("train_8_cars_coupled", true)] {
        let v = train(coupled);
        let m = VehicleTrackModel::<c64>::symplectic(&v, &t, &v.contact_positions(x0)).unwrap();
        let pseudo: Vec<c64> = (0..32).map(|j| c64::from_polar(1e-3, j as f64)).collect();
        g.bench_function(name, |b| b.iter(|| m.transfer(black_box(OMEGA)).unwrap()));
        g.bench_function(format!("{name}_pseudo_response"), |b| {
            b.iter(|| m.pseudo_response(black_box(OMEGA), &pseudo).unwrap())
        });
        g.bench_function(format!("{name}_rail_receptance"), |b| {
            b.iter(|| m.rail_receptance(black_box(OMEGA)).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .measurement_time(std::time::Duration::from_secs(3))
        .warm_up_time(std::time::Duration::from_secs(1));
    targets = paper_as_data
}
criterion_main!(benches);
