//! Criterion benchmarks of the per-frequency core (c64; the c32 track solve in `c32_track_solve`). Run with
//! `cargo bench -p railvib-benches`; CI lints them but does not run them.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
mod common;
use common::*;
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::TrackParams;
use std::f64::consts::PI;
use std::hint::black_box;

const OMEGA: f64 = 2.0 * PI * 80.0;

fn one_frequency(c: &mut Criterion) {
    let m = paper_model(&TrackParams::default()).unwrap();
    let general = lapack_model(&TrackParams::default()).unwrap();
    let lags = m.lags(100.0 / 3.6);
    let s = PaperComposite::new().temporal_psd(OMEGA, 100.0 / 3.6);
    let mut g = c.benchmark_group("one_frequency_all_responses");
    g.bench_function("symplectic_fast", |b| {
        b.iter(|| all_responses(&m, black_box(OMEGA), &lags, s).unwrap())
    });
    g.bench_function("symplectic_one_load_case", |b| {
        b.iter(|| one_load_case(&m, black_box(OMEGA), &lags, s).unwrap())
    });
    g.bench_function("symplectic_receptance_general", |b| {
        b.iter(|| {
            pem_all(
                &general.transfer(black_box(OMEGA)).unwrap().h,
                OMEGA,
                &lags,
                s,
            )
        })
    });
    g.bench_function("symplectic_26x26", |b| {
        b.iter(|| pem_all(&m.transfer_26(black_box(OMEGA)).unwrap().h, OMEGA, &lags, s))
    });
    let fem = fem_model(20.0).unwrap();
    g.bench_function("fem_banded_20m", |b| {
        b.iter(|| pem_all(&fem.transfer(black_box(OMEGA)).unwrap().h, OMEGA, &lags, s))
    });
    g.finish();
    let h = m.transfer(OMEGA).unwrap().h;
    let mut g = c.benchmark_group("pem_vs_direct");
    g.bench_function("pem", |b| {
        b.iter(|| pem_all(black_box(&h), OMEGA, &lags, s))
    });
    g.bench_function("direct_hsht", |b| {
        b.iter(|| direct_all(black_box(&h), OMEGA, &lags, s))
    });
    g.finish();
    let mut g = c.benchmark_group("elements_per_span");
    for ne in [1usize, 2, 4, 8] {
        let m = paper_model(&TrackParams {
            elements_per_span: ne,
            ..TrackParams::default()
        })
        .unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(ne), &ne, |b, _| {
            b.iter(|| all_responses(&m, black_box(OMEGA), &lags, s).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("fem_margin_m");
    for margin in [20.0, 60.0, 200.0] {
        let fem = fem_model(margin).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(margin), &margin, |b, _| {
            b.iter(|| fem.transfer(black_box(OMEGA)).unwrap())
        });
    }
    g.finish();
}

fn sweeps(c: &mut Criterion) {
    railvib::single_threaded_blas();
    let m = paper_model(&TrackParams::default()).unwrap();
    let f: Vec<f64> = railvib::stats::log_grid(0.5, 1000.0, 10_000);
    let mut g = c.benchmark_group("sweep_10000_frequencies");
    g.sample_size(10);
    g.bench_function("serial", |b| {
        b.iter(|| sweep(&m, black_box(&f), false).unwrap())
    });
    g.bench_function("parallel", |b| {
        b.iter(|| sweep(&m, black_box(&f), true).unwrap())
    });
    g.finish();
    // a sweep of cases: eight whole scenario runs over speed, one per task
    let mut g = c.benchmark_group("sweep_8_cases");
    g.sample_size(10);
    g.bench_function("serial", |b| b.iter(|| case_sweep(false).unwrap()));
    g.bench_function("parallel", |b| b.iter(|| case_sweep(true).unwrap()));
    g.finish();
}

/// A whole `Scenario::run` (output grid of 2000 points and the σ quadrature), one core, at the
/// speeds of the bounded-work issue: the cost does not grow as the speed falls. Beside it, σ by
/// the trapezoidal rule on the converged grid at 100 km/h (its size grows as 1/V).
fn runs_by_speed(c: &mut Criterion) {
    railvib::single_threaded_blas();
    let mut g = c.benchmark_group("scenario_run_kmh");
    g.sample_size(10);
    for kmh in [100.0, 10.0, 1.0, 0.1, 0.001] {
        let sc = railvib::study::Scenario::paper()
            .with("excitation.speed_kmh", kmh)
            .unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(kmh), &kmh, |b, _| {
            b.iter(|| sc.run::<railvib::c64>(false, &|_, _| {}).unwrap())
        });
    }
    g.finish();
    let sc = railvib::study::Scenario::paper();
    let m = paper_model(&TrackParams::default()).unwrap();
    let grid = sc.converged_grid();
    let mut g = c.benchmark_group("sigma_100kmh");
    g.sample_size(10);
    g.bench_function("converged_grid_trapezoid", |b| {
        b.iter(|| sweep(&m, black_box(&grid), false).unwrap())
    });
    let bands = [railvib::coupled::filon::BandVariance::new(
        railvib::coupled::Response::WheelForce(0),
        0.5,
        1000.0,
    )];
    let spectrum = railvib::irregularity::PaperComposite::new();
    g.bench_function("filon_quadrature", |b| {
        b.iter(|| {
            railvib::coupled::filon::variances(&m, &spectrum, sc.speed, &bands, 0.5, false).unwrap()
        })
    });
    g.finish();
}

/// One Newmark step of the fixed-contact system, the paper's case (viscous damping, 20 m
/// margins), at the step that resolves 1000 Hz (1/16000 s): steps per second, and so the cost
/// of a 60 s record (960 000 steps).
fn time_domain(c: &mut Criterion) {
    use railvib::time::{newmark_step, FixedContact, NewmarkSystem, State};
    let track = TrackParams {
        damping: railvib::track::Damping::Viscous,
        ..TrackParams::default()
    };
    let v = railvib::vehicle::VehicleParams::default();
    let sys = FixedContact::new(&v, &track, 0.27, 20.0, 100.0 / 3.6, 1.0 / 16000.0).unwrap();
    let mut st = State::rest(sys.len());
    let f = sys.load(&[1e-3, 0.0, -1e-3, 0.0]);
    let mut g = c.benchmark_group("time_domain");
    g.bench_function("newmark_step_fixed_contact_20m", |b| {
        b.iter(|| newmark_step(&sys, &mut st, black_box(&f)))
    });
    // the same step of a vehicle on two three-axle bogies (12 dofs, 6 contacts) as data
    let lv = railvib::vehicle::layouts::three_axle_bogies(&Default::default()).unwrap();
    let x = lv.contact_positions(0.27);
    let six =
        FixedContact::from_vehicle(&lv, &track, &x, 20.0, 100.0 / 3.6, 1.0 / 16000.0).unwrap();
    let mut st6 = State::rest(six.len());
    let f6 = six.load(&[1e-3, 0.0, -1e-3, 0.0, 1e-3, 0.0]);
    g.bench_function("newmark_step_fixed_contact_three_axle_20m", |b| {
        b.iter(|| newmark_step(&six, &mut st6, black_box(&f6)))
    });
    // one LAPACK solve of a 4 × 4 system through ndarray_linalg (allocations included): the
    // contact system solves W × W systems by its own elimination instead, several times a
    // step under Hertz's law (time::vehicle_data::solve_dense), because of this cost against
    // the step's
    {
        use ndarray_linalg::Solve;
        let a = ndarray::Array2::from_shape_fn((4, 4), |(i, j)| {
            if i == j {
                4.0
            } else {
                1.0 / (1.0 + (i + j) as f64)
            }
        });
        let rhs = ndarray::Array1::from(vec![1.0, 2.0, 3.0, 4.0]);
        g.bench_function("lapack_solve_4x4", |b| {
            b.iter(|| black_box(&a).solve(black_box(&rhs)).unwrap())
        });
    }
    // a whole Monte Carlo sample of 2 s recorded after 0.5 s (40 000 steps, the profile's FFTs
    // and the statistics included): ×24 for a 60 s record
    let mc = railvib::time::MonteCarlo {
        band_hz: (0.5, 1000.0),
        duration_s: 2.0,
        warm_up_s: 0.5,
        samples: 1,
        seed: 1,
    };
    let spectrum = railvib::irregularity::PaperComposite::new();
    g.bench_function("monte_carlo_sample_2s_0.5_1000hz", |b| {
        b.iter(|| mc.run(&sys, &spectrum, false, &|_, _| {}).unwrap())
    });
    // the general system (contact forces as unknowns): fixed points, linear and Hertz, and
    // moving points on tracks of 100–1600 m (the cost per step against the track's length)
    use railvib::time::{ContactLaw, ContactOptions, ContactSystem, Motion};
    let h = 1.0 / 16000.0;
    let speed = 100.0 / 3.6;
    let options = |law, motion| ContactOptions {
        first_wheel_offset: 0.27,
        margin: 20.0,
        speed,
        time_step: h,
        law,
        motion,
    };
    let r = [1e-5, 0.0, -1e-5, 0.0];
    for (name, law) in [("linear", ContactLaw::Linear), ("hertz", ContactLaw::Hertz)] {
        let sys = ContactSystem::new(&v, &track, &options(law, Motion::Fixed)).unwrap();
        let mut run = sys.start();
        g.bench_function(format!("contact_step_fixed_{name}_20m"), |b| {
            b.iter(|| sys.step(&mut run, black_box(&r)).unwrap())
        });
    }
    for length in [100.0, 400.0, 1600.0] {
        let travel = length - 70.0;
        let motion = Motion::Moving {
            travel_m: travel,
            track_length_m: length,
        };
        let sys = ContactSystem::new(&v, &track, &options(ContactLaw::Linear, motion)).unwrap();
        let mut run = sys.start();
        g.bench_function(format!("contact_step_moving_linear_{length}m"), |b| {
            b.iter(|| {
                if run.travelled + speed * h > travel {
                    run = sys.start();
                }
                sys.step(&mut run, black_box(&r)).unwrap()
            })
        });
    }
    g.finish();
}

/// The rail models and the super-cells: one coupled transfer per rail model (the kernel path;
/// Timoshenko with 1 and 12 elements per span), the exact span's dynamic stiffness alone, and
/// the infinite chain of a pattern of 1–20 spans by cyclic reduction (its cost against its
/// number of spans).
fn rail_models(c: &mut Criterion) {
    use railvib::track::rail::exact_span_stiffness;
    use railvib::track::{pattern::Pattern, RailModel};
    let mut g = c.benchmark_group("rail_models");
    use railvib::track::RailElement;
    for (name, model, ne, element) in [
        (
            "euler_bernoulli_1",
            RailModel::EulerBernoulli,
            1,
            RailElement::Finite,
        ),
        (
            "timoshenko_1",
            RailModel::Timoshenko,
            1,
            RailElement::Finite,
        ),
        (
            "timoshenko_12",
            RailModel::Timoshenko,
            12,
            RailElement::Finite,
        ),
        (
            "timoshenko_exact",
            RailModel::Timoshenko,
            1,
            RailElement::Exact,
        ),
    ] {
        let p = TrackParams {
            rail_model: model,
            elements_per_span: ne,
            rail_element: element,
            ..TrackParams::default()
        };
        let m = paper_model(&p).unwrap();
        g.bench_function(format!("transfer_{name}"), |b| {
            b.iter(|| m.transfer(black_box(OMEGA)).unwrap())
        });
    }
    let s = TrackParams {
        rail_model: RailModel::Timoshenko,
        ..TrackParams::default()
    }
    .rail_section();
    g.bench_function("exact_span_stiffness_timoshenko", |b| {
        b.iter(|| exact_span_stiffness(&s, 0.54, black_box(OMEGA), railvib::c64::new(1.0, 0.0)))
    });
    for spans in [1usize, 5, 10, 20] {
        let pat = Pattern::uniform(&TrackParams::default(), spans).unwrap();
        let cell = pat.cell::<railvib::c64>().unwrap();
        let x = pat.rail_point(&cell, 0.2);
        g.bench_function(format!("pattern_reduction_receptance_{spans}_spans"), |b| {
            b.iter(|| {
                let ch = cell.solve_by_reduction(black_box(OMEGA)).unwrap();
                let p = ch.prepare(&x);
                ch.receptance(&p, &p)
            })
        });
    }
    g.finish();
}

/// The track's per-frequency solve in single precision (issue #26): `Track::<c32>::solve`,
/// whose condensation, Newton-refined semi-infinite stiffnesses and loaded cell are in double
/// precision and checked (`railvib::periodic::single`), against `Track::<c64>::solve` and
/// against the single-precision wave split alone (`PeriodicCell::waves`, c32 condensation, S
/// and its eigenvectors: the bulk of the former all-c32 route, which no longer exists).
fn c32_track_solve(c: &mut Criterion) {
    use railvib::track::Track;
    use railvib::{c32, c64};
    let mut g = c.benchmark_group("c32_track_solve");
    for ne in [1usize, 4] {
        let p = TrackParams {
            elements_per_span: ne,
            ..TrackParams::default()
        };
        let t32 = Track::<c32>::new(&p).unwrap();
        let t64 = Track::<c64>::new(&p).unwrap();
        g.bench_function(BenchmarkId::new("c32_checked", ne), |b| {
            b.iter(|| t32.solve(black_box(OMEGA)).unwrap())
        });
        g.bench_function(BenchmarkId::new("c64", ne), |b| {
            b.iter(|| t64.solve(black_box(OMEGA)).unwrap())
        });
        g.bench_function(BenchmarkId::new("c32_wave_split_only", ne), |b| {
            b.iter(|| t32.cell().waves(black_box(OMEGA as f32)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    one_frequency,
    sweeps,
    runs_by_speed,
    time_domain,
    rail_models,
    c32_track_solve
);
criterion_main!(benches);
