//! The validation of a whole sweep before anything is computed (issue 27): `Sweep::new` (fast)
//! on grids of 1e5 cases, and on grids of 1e4 whose every 10 cases have their own vehicle,
//! band, track or wheel offset (what each distinct value of those costs); a grid of 1e5 whose
//! every case has its own vehicle, and one of 1e5 whose every 10 cases have their own track; and
//! `Sweep::validate_full` (each case built in full) on 100 cases for scale. Run with `cargo bench -p railvib-benches --bench sweep_validation`.
use criterion::{criterion_group, criterion_main, Criterion};
use railvib::study::{Scenario, Sweep};
use std::hint::black_box;
use std::path::Path;

fn base() -> Scenario {
    Scenario::from_toml_str(
        "[analysis]\nf_max_hz = 100.0\n",
        "bench.toml",
        Path::new("."),
    )
    .expect("a valid base")
}

fn sets(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn sweep_validation(c: &mut Criterion) {
    let base = base();
    // 250 speeds x 20 railpads x 4 dampings x 5 densities: 80 models, 5000 quadrature counts
    let grid = sets(&[
        "excitation.speed_kmh=50:299:1",
        "track.railpad_stiffness=1e8:2.9e8:1e7",
        "vehicle.primary_damping=1e4:1.3e4:1e3",
        "analysis.grid_density=0.3:0.7:0.1",
    ]);
    // every case its own count of quadrature nodes (speed, band, density and vehicle vary)
    let counts = sets(&[
        "excitation.speed_kmh=50:149:1",
        "analysis.f_max_hz=50:95:5",
        "analysis.grid_density=0.1:1:0.1",
        "vehicle.primary_damping=1e4:1.9e4:1e3",
    ]);
    // every case its own vehicle: 1000 car-body masses x 10 speeds
    let vehicles = sets(&[
        "vehicle.car_body_mass=30000:39990:10",
        "excitation.speed_kmh=50:140:10",
    ]);
    // every case its own band, track or wheel offset: 1000 values x 10 speeds
    let bands = sets(&[
        "analysis.f_max_hz=50:99.95:0.05",
        "excitation.speed_kmh=50:140:10",
    ]);
    let tracks = sets(&[
        "track.railpad_stiffness=1e8:1.999e8:1e5",
        "excitation.speed_kmh=50:140:10",
    ]);
    let offsets = sets(&[
        "track.first_wheel_offset=0.01:0.5095:0.0005",
        "excitation.speed_kmh=50:140:10",
    ]);
    // every case its own vehicle: 1000 car-body masses x 100 primary stiffnesses
    let vehicles_1e5 = sets(&[
        "vehicle.car_body_mass=30000:39990:10",
        "vehicle.primary_stiffness=1e6:1.99e6:1e4",
    ]);
    // every 10 cases their own track: 1e4 railpad stiffnesses x 10 speeds
    let tracks_1e4 = sets(&[
        "track.railpad_stiffness=1e8:1.9999e8:1e4",
        "excitation.speed_kmh=50:140:10",
    ]);
    let small = sets(&[
        "excitation.speed_kmh=50:59:1",
        "track.railpad_stiffness=1e8:1.9e8:1e7",
    ]);
    for (name, s) in [
        ("grid", &grid),
        ("counts", &counts),
        ("vehicles", &vehicles),
        ("bands", &bands),
        ("tracks", &tracks),
        ("offsets", &offsets),
        ("vehicles_1e5", &vehicles_1e5),
        ("tracks_1e4", &tracks_1e4),
        ("small", &small),
    ] {
        let n = Sweep::new(&base, s).expect("a valid sweep").len();
        eprintln!("{name}: {n} cases");
    }
    let mut g = c.benchmark_group("sweep_validation");
    g.sample_size(10);
    g.bench_function("fast_1e5_cases_80_models", |b| {
        b.iter(|| Sweep::new(&base, black_box(&grid)).expect("valid"))
    });
    g.bench_function("fast_1e5_cases_1e5_quadrature_counts", |b| {
        b.iter(|| Sweep::new(&base, black_box(&counts)).expect("valid"))
    });
    g.bench_function("fast_1e4_cases_1e3_vehicles", |b| {
        b.iter(|| Sweep::new(&base, black_box(&vehicles)).expect("valid"))
    });
    g.bench_function("fast_1e4_cases_1e3_bands", |b| {
        b.iter(|| Sweep::new(&base, black_box(&bands)).expect("valid"))
    });
    g.bench_function("fast_1e4_cases_1e3_tracks", |b| {
        b.iter(|| Sweep::new(&base, black_box(&tracks)).expect("valid"))
    });
    g.bench_function("fast_1e4_cases_1e3_offsets", |b| {
        b.iter(|| Sweep::new(&base, black_box(&offsets)).expect("valid"))
    });
    g.bench_function("fast_1e5_cases_1e5_vehicles", |b| {
        b.iter(|| Sweep::new(&base, black_box(&vehicles_1e5)).expect("valid"))
    });
    g.bench_function("fast_1e5_cases_1e4_tracks", |b| {
        b.iter(|| Sweep::new(&base, black_box(&tracks_1e4)).expect("valid"))
    });
    g.bench_function("fast_100_cases", |b| {
        b.iter(|| Sweep::new(&base, black_box(&small)).expect("valid"))
    });
    g.bench_function("full_100_cases", |b| {
        b.iter(|| Sweep::validate_full(&base, black_box(&small)).expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, sweep_validation);
criterion_main!(benches);
