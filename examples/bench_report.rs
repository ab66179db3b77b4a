//! Measures the per-frequency costs of every formulation on this machine in one run and prints a
//! table with the ratios the paper's method is about (FEM / symplectic, direct H*SHᵀ / PEM,
//! serial / parallel) and how the cost grows with elements per span and FEM margin.
//! `--quick` makes a hundredth of the repetitions (a smoke test). `--budget [FILTER]` instead
//! prints (for the scenarios whose name contains FILTER, else all),
//! for a spread of scenarios (`run` on each track model, patterns, 64 elements per span, FEM
//! margins; `track`; `simulate` with fixed and moving contact points and Hertz contact), the
//! estimate of `railvib::study::budget` beside the measured serial seconds and their ratio, and
//! exits with status 1 when a ratio is outside [0.5, 2]. With `--json` the standard
//! output is exactly one JSON object:
//! `{"per_frequency_us": {"symplectic_receptance": …, "symplectic_one_load_case": …,
//!   "symplectic_receptance_general": …, "symplectic_26x26": …, "fem_banded_20m": …,
//!   "direct_hsht": …, "pem": …, "timoshenko_exact": …, "pattern_10_spans": …},
//!   "sweep_10000_ms": …, "parallel_speedup": …, …}`.
//!
//! `"case_sweep_ms"`, `"parallel_speedup_cases"`, `"two_thread_ceiling"` and
//! `"parallel_speedup_of_ceiling"` follow: a sweep of eight cases over speed (each a whole
//! scenario run) serial and parallel, the speed-up that two threads sharing nothing but the
//! model reach on this machine (what bounds the sweeps'), measured in the same rounds as the
//! sweep's serial/parallel pairs, and the median over rounds of the sweep's speed-up divided by
//! that round's ceiling; `"arithmetic_two_thread_ceiling"` is the same for a loop of pure
//! arithmetic (no memory, no model) of about the serial sweep's duration, in the same rounds.
//!
//! (Timings here use `std::time::Instant`: each number is the median of repeated runs in this
//! process; speed-ups are medians of serial/parallel pairs run back to back, so that the
//! machine's slow and fast moments fall on both sides. `cargo bench` gives the same
//! measurements with criterion's statistics.)
mod common;
#[path = "../benches/common/mod.rs"]
mod workloads;
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::TrackParams;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;
use workloads::*;

/// The median of a sample.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median over 7 repeats of the mean time of `n` calls, in µs.
fn time_us(n: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..7)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..n {
                    f();
                }
                t.elapsed().as_secs_f64() * 1e6 / n as f64
            })
            .collect(),
    )
}

/// `pairs` back-to-back runs of `serial` then `parallel` (seconds each): the medians of each
/// and the median of the pairs' ratios.
fn paired(
    pairs: usize,
    mut serial: impl FnMut() -> f64,
    mut parallel: impl FnMut() -> f64,
) -> (f64, f64, f64) {
    let (mut s, mut p, mut r) = (vec![], vec![], vec![]);
    for _ in 0..pairs {
        let (a, b) = (serial(), parallel());
        s.push(a);
        p.push(b);
        r.push(a / b);
    }
    (median(s), median(p), median(r))
}

/// `n` dependent multiply-adds: arithmetic that touches no memory, for the machine's own
/// two-thread scaling.
fn spin(n: u64) -> f64 {
    let mut x = 1.0f64;
    for i in 0..n {
        x = black_box(x * 1.000_000_1 + (i & 7) as f64 * 1e-9);
    }
    x
}

/// Seconds of one call of `f`.
fn secs(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// CPU seconds this process has used (`/proc/self/stat`'s user and system times, in the
/// kernel's clock ticks of 10 ms): one-core seconds whatever else the machine runs.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // the fields after the command name's closing parenthesis; utime and stime are 14 and 15
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

/// `--budget`: each scenario's estimate (`study::budget`) beside its measured one-core
/// seconds (serial; CPU time, so that other work on the machine does not count), and their
/// ratio; exits with status 1 when a ratio falls outside [0.5, 2].
fn budget_report() {
    use railvib::study::Scenario;
    enum Cmd {
        Run,
        Track,
        Simulate,
    }
    let viscous = "[track]\ndamping = \"viscous\"\n";
    let fixed = |extra: &str, f_max: f64, dur: f64| {
        format!("{viscous}{extra}[analysis]\nf_min_hz = 2.0\nf_max_hz = {f_max}\n[simulation]\nduration_s = {dur}\nwarm_up_s = 0.5\nsamples = 1\n")
    };
    let moving = |len: f64, contact: &str, dur: f64| {
        format!("{viscous}[analysis]\nf_min_hz = 2.0\nf_max_hz = 200.0\n[simulation]\nmode = \"moving\"\ncontact = \"{contact}\"\ntrack_length_m = {len}\nduration_s = {dur}\nwarm_up_s = 0.5\nsamples = 1\n")
    };
    let positions: Vec<String> = (0..100)
        .map(|i| format!("{:.3}", 0.006 * i as f64))
        .collect();
    let at = format!("receptance_at = [{}]\n", positions.join(", "));
    let cases: Vec<(&str, Cmd, String)> = vec![
        ("run: the paper's case", Cmd::Run, String::new()),
        ("run: rigid track", Cmd::Run, "[analysis]\nmodel = \"rigid\"\n".into()),
        ("run: 8 elements per span", Cmd::Run, "[track]\nelements_per_span = 8\n".into()),
        ("run: 64 elements per span, 10-50 Hz", Cmd::Run, "[track]\nelements_per_span = 64\n[analysis]\nf_min_hz = 10.0\nf_max_hz = 50.0\npoints = 50\n".into()),
        ("run: FEM, 20 m margins, 2-200 Hz", Cmd::Run, "[analysis]\nmodel = \"fem\"\nfem_margin = 20.0\nf_min_hz = 2.0\nf_max_hz = 200.0\npoints = 200\n".into()),
        ("run: FEM, 100 m margins, 2-100 Hz", Cmd::Run, "[analysis]\nmodel = \"fem\"\nfem_margin = 100.0\nf_min_hz = 2.0\nf_max_hz = 100.0\npoints = 200\n".into()),
        ("run: a pattern of 10 spans", Cmd::Run, "[track.pattern]\nspans = 10\n".into()),
        ("run: a pattern of 42 spans, 10-50 Hz", Cmd::Run, "[track.pattern]\nspans = 42\n[analysis]\nf_min_hz = 10.0\nf_max_hz = 50.0\npoints = 50\n".into()),
        ("track: 1000 points", Cmd::Track, "[analysis]\npoints = 1000\n".into()),
        ("track: 1000 points, 100 positions", Cmd::Track, format!("[analysis]\npoints = 1000\n{at}")),
        ("track: Timoshenko, 32 elements, 100 positions", Cmd::Track, format!("[track]\nrail_model = \"timoshenko\"\nelements_per_span = 32\n[analysis]\nf_min_hz = 2.0\nf_max_hz = 100.0\npoints = 500\n{at}")),
        ("track: a pattern of 10 spans", Cmd::Track, "[track.pattern]\nspans = 10\n[analysis]\npoints = 1000\n".into()),
        ("simulate: fixed contact, 1000 Hz, 4 s", Cmd::Simulate, fixed("", 1000.0, 4.0)),
        ("simulate: fixed contact, 8 elements, 1000 Hz, 1 s", Cmd::Simulate, fixed("elements_per_span = 8\n", 1000.0, 1.0)),
        ("simulate: Hertz at fixed points, 1000 Hz, 2 s", Cmd::Simulate, fixed("", 1000.0, 2.0).replace("samples = 1", "samples = 1\ncontact = \"hertz\"")),
        ("simulate: moving, just enough track, 4 s", Cmd::Simulate, moving(0.0, "linear", 4.0)),
        ("simulate: moving, 500 m, 1 s", Cmd::Simulate, moving(500.0, "linear", 1.0)),
        ("simulate: moving, 2000 m, 0.2 s", Cmd::Simulate, moving(2000.0, "linear", 0.2)),
        ("simulate: moving Hertz, 500 m, 1 s", Cmd::Simulate, moving(500.0, "hertz", 1.0)),
    ];
    let only: Option<String> = std::env::args().skip_while(|a| a != "--budget").nth(1);
    let mut bad = 0;
    println!("| scenario | estimated s | measured s | ratio |\n|---|---|---|---|");
    for (name, cmd, text) in cases {
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let sc = common::or_fail(Scenario::from_toml_str(
            &text,
            "budget.toml",
            std::path::Path::new("."),
        ));
        let estimate = match cmd {
            Cmd::Run => common::or_fail(sc.work()).seconds(),
            Cmd::Track => common::or_fail(sc.track_work()).seconds(),
            Cmd::Simulate => sc.simulate_work().seconds(),
        };
        let measured = {
            let start = cpu_seconds();
            match cmd {
                Cmd::Run => {
                    black_box(common::or_fail(sc.run::<railvib::c64>(false, &|_, _| {})));
                }
                Cmd::Track => {
                    black_box(common::or_fail(sc.track_tables::<railvib::c64>()));
                }
                Cmd::Simulate => {
                    black_box(common::or_fail(sc.simulate(false, &|_, _| {})));
                }
            }
            cpu_seconds() - start
        };
        let ratio = estimate / measured;
        let flag = if (0.5..=2.0).contains(&ratio) {
            ""
        } else {
            bad += 1;
            " (outside [0.5, 2])"
        };
        println!("| {name} | {estimate:.3} | {measured:.3} | {ratio:.2}{flag} |");
    }
    if bad > 0 {
        eprintln!("error: {bad} estimates outside [0.5, 2] of the measured time");
        std::process::exit(1);
    }
}

fn main() {
    if std::env::args().any(|a| a == "--budget") {
        railvib::single_threaded_blas();
        return budget_report();
    }
    let args = common::args();
    // --quick: a hundredth of the repetitions (a smoke test; the timings are noisy)
    let reps = |n: usize| if args.quick { (n / 100).max(1) } else { n };
    railvib::single_threaded_blas();
    let w = 2.0 * PI * 80.0;
    let m = common::or_fail(paper_model(&TrackParams::default()));
    let general = common::or_fail(lapack_model(&TrackParams::default()));
    let lags = m.lags(100.0 / 3.6);
    let s = PaperComposite::new().temporal_psd(w, 100.0 / 3.6);
    let t_fast = time_us(reps(20_000), || {
        black_box(all_responses(&m, black_box(w), &lags, s).unwrap());
    });
    let t_one = time_us(reps(20_000), || {
        black_box(one_load_case(&m, black_box(w), &lags, s).unwrap());
    });
    let t_gen = time_us(reps(500), || {
        black_box(pem_all(
            &general.transfer(black_box(w)).unwrap().h,
            w,
            &lags,
            s,
        ));
    });
    let t_26 = time_us(reps(500), || {
        black_box(pem_all(
            &m.transfer_26(black_box(w)).unwrap().h,
            w,
            &lags,
            s,
        ));
    });
    let fems: Vec<(f64, f64)> = [20.0, 60.0, 200.0]
        .iter()
        .map(|&mg| {
            let fem = common::or_fail(fem_model(mg));
            (
                mg,
                time_us(reps(100), || {
                    black_box(pem_all(&fem.transfer(black_box(w)).unwrap().h, w, &lags, s));
                }),
            )
        })
        .collect();
    let h = m.transfer(w).unwrap().h;
    let t_pem = time_us(reps(100_000), || {
        black_box(pem_all(black_box(&h), w, &lags, s));
    });
    let t_dir = time_us(reps(20_000), || {
        black_box(direct_all(black_box(&h), w, &lags, s));
    });
    let nes: Vec<(usize, f64)> = [1usize, 2, 4, 8]
        .iter()
        .map(|&ne| {
            let mm = common::or_fail(paper_model(&TrackParams {
                elements_per_span: ne,
                ..TrackParams::default()
            }));
            (
                ne,
                time_us(reps(5000), || {
                    black_box(all_responses(&mm, black_box(w), &lags, s).unwrap());
                }),
            )
        })
        .collect();
    // the new models: the exact Timoshenko span (on the kernel) and a pattern of ten spans
    // (cyclic reduction on its cell)
    let exact = common::or_fail(paper_model(&TrackParams {
        rail_model: railvib::track::RailModel::Timoshenko,
        rail_element: railvib::track::RailElement::Exact,
        ..TrackParams::default()
    }));
    let t_exact = time_us(reps(5000), || {
        black_box(all_responses(&exact, black_box(w), &lags, s).unwrap());
    });
    let pattern = common::or_fail(
        railvib::track::pattern::Pattern::uniform(&TrackParams::default(), 10).and_then(|p| {
            railvib::coupled::CoupledModel::<railvib::c64>::on_pattern(
                &railvib::vehicle::VehicleParams::default(),
                &p,
                0.2,
            )
        }),
    );
    let t_pattern = time_us(reps(200), || {
        black_box(all_responses(&pattern, black_box(w), &lags, s).unwrap());
    });
    // the time domain: one Newmark step of the fixed-contact system (paper's case, viscous
    // track damping, 20 m margins) at the step that resolves 1000 Hz (1/16000 s), and a whole
    // Monte Carlo sample (profile FFTs and statistics included) of 2 s after 0.5 s of warm-up,
    // from which a 60 s record after 2 s of warm-up is extrapolated per simulated second
    use railvib::time::NewmarkSystem;
    let h = 1.0 / 16000.0;
    let sys = common::or_fail(railvib::time::FixedContact::new(
        &railvib::vehicle::VehicleParams::default(),
        &TrackParams {
            damping: railvib::track::Damping::Viscous,
            ..TrackParams::default()
        },
        0.27,
        20.0,
        100.0 / 3.6,
        h,
    ));
    let load = sys.load(&[1e-3, 0.0, -1e-3, 0.0]);
    let mut state = railvib::time::State::rest(sys.len());
    let t_step = time_us(reps(20_000), || {
        railvib::time::newmark_step(&sys, &mut state, black_box(&load));
    });
    let mc = railvib::time::MonteCarlo {
        band_hz: (0.5, 1000.0),
        duration_s: if args.quick { 0.05 } else { 2.0 },
        warm_up_s: if args.quick { 0.0125 } else { 0.5 },
        samples: 1,
        seed: 1,
    };
    let mc_spectrum = railvib::irregularity::PaperComposite::new();
    let t_sample = median(
        (0..if args.quick { 1 } else { 3 })
            .map(|_| {
                secs(|| {
                    black_box(mc.run(&sys, &mc_spectrum, false, &|_, _| {}).unwrap());
                })
            })
            .collect(),
    );
    let record_60s = t_sample / (mc.duration_s + mc.warm_up_s) * 62.0;
    let grid = railvib::stats::log_grid(0.5, 1000.0, 10_000);
    let pairs = if args.quick { 1 } else { 15 };
    // the sweep's serial/parallel pairs and the two-thread ceiling, interleaved round by round
    // so that each round's ratio and ceiling are measured at the same moment of this machine
    let (mut ser, mut par, mut ratio, mut ceil, mut of_ceiling, mut arith) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..pairs {
        let a = secs(|| {
            black_box(sweep(&m, &grid, false).unwrap());
        });
        let b = secs(|| {
            black_box(sweep(&m, &grid, true).unwrap());
        });
        let (one, two) = two_threads(&m, if args.quick { 200 } else { 10_000 });
        // a loop of pure arithmetic (no memory) of about the serial sweep's duration
        let spins = if args.quick { 60_000 } else { 3_000_000 };
        let (s1, s2) = (
            secs(|| {
                black_box(spin(spins));
            }),
            secs(|| {
                std::thread::scope(|sc| {
                    let h = sc.spawn(|| spin(spins / 2));
                    black_box(spin(spins / 2));
                    black_box(h.join().ok());
                })
            }),
        );
        arith.push(s1 / s2);
        ser.push(a);
        par.push(b);
        ratio.push(a / b);
        ceil.push(one / two);
        of_ceiling.push((a / b) / (one / two));
    }
    let (t_ser, t_par, speedup) = (median(ser), median(par), median(ratio));
    let (ceiling, of_ceiling, arith) = (median(ceil), median(of_ceiling), median(arith));
    let (t_ser, t_par) = (t_ser * 1e6, t_par * 1e6);
    // the serial sweep with the kernels' baseline copies against their AVX2 copies (the
    // default where the processor has AVX2; bit-identical results), in back-to-back pairs
    let avx2 = railvib::isa::vector_extensions();
    let (t_base, t_avx, isa_speedup) = paired(
        pairs,
        || {
            railvib::isa::baseline_only(|| {
                secs(|| {
                    black_box(sweep(&m, &grid, false).unwrap());
                })
            })
        },
        || {
            secs(|| {
                black_box(sweep(&m, &grid, false).unwrap());
            })
        },
    );
    let (c_ser, c_par, c_speedup) = paired(
        if args.quick { 1 } else { 5 },
        || {
            secs(|| {
                black_box(case_sweep(false).unwrap());
            })
        },
        || {
            secs(|| {
                black_box(case_sweep(true).unwrap());
            })
        },
    );
    if args.json {
        println!(
            "{{\"per_frequency_us\": {{\"symplectic_receptance\": {t_fast:.3}, \"symplectic_one_load_case\": {t_one:.3}, \"symplectic_receptance_general\": {t_gen:.3}, \"symplectic_26x26\": {t_26:.3}, \"fem_banded_20m\": {:.3}, \"direct_hsht\": {t_dir:.3}, \"pem\": {t_pem:.3}, \"timoshenko_exact\": {t_exact:.3}, \"pattern_10_spans\": {t_pattern:.3}}}, \"sweep_10000_ms\": {{\"serial\": {:.3}, \"parallel\": {:.3}}}, \"parallel_speedup\": {speedup:.3}, \"case_sweep_ms\": {{\"serial\": {:.1}, \"parallel\": {:.1}}}, \"parallel_speedup_cases\": {c_speedup:.3}, \"two_thread_ceiling\": {ceiling:.3}, \"parallel_speedup_of_ceiling\": {of_ceiling:.3}, \"arithmetic_two_thread_ceiling\": {arith:.3}, \"time_domain\": {{\"newmark_step_us\": {t_step:.3}, \"steps_per_second\": {:.0}, \"monte_carlo_sample_ms\": {:.1}, \"record_60s_s\": {record_60s:.2}}}, \"vector_extensions\": {{\"avx2\": {avx2}, \"sweep_serial_baseline_ms\": {:.3}, \"sweep_serial_ms\": {:.3}, \"speedup\": {isa_speedup:.3}}}}}",
            fems[0].1,
            t_ser / 1e3,
            t_par / 1e3,
            c_ser * 1e3,
            c_par * 1e3,
            1e6 / t_step,
            t_sample * 1e3,
            t_base * 1e3,
            t_avx * 1e3
        );
        return;
    }
    println!(
        "machine: {} cores (std::thread::available_parallelism), c64, frequency 80 Hz\n",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!("| one frequency, all 18 responses | µs | ratio to fast path |\n|---|---|---|");
    println!("| symplectic, fast path (receptance coupling, stack arithmetic) | {t_fast:.2} | 1 |");
    println!(
        "| the same, PEM's one load case (what sweeps run) | {t_one:.2} | {:.2} |",
        t_one / t_fast
    );
    println!(
        "| symplectic, general LAPACK receptance path | {t_gen:.2} | {:.1} |",
        t_gen / t_fast
    );
    println!(
        "| symplectic, the paper's 26x26 system | {t_26:.2} | {:.1} |",
        t_26 / t_fast
    );
    for (mg, t) in &fems {
        println!(
            "| FEM track, banded, {mg} m margins | {t:.2} | {:.1} |",
            t / t_fast
        );
    }
    println!(
        "| the exact Timoshenko span (two-dof kernel) | {t_exact:.2} | {:.1} |",
        t_exact / t_fast
    );
    println!(
        "| a pattern of ten spans (cyclic reduction) | {t_pattern:.2} | {:.1} |",
        t_pattern / t_fast
    );
    println!("\n| PEM against the direct product (18 outputs, 4 inputs) | µs |\n|---|---|");
    println!("| PEM (eq. 6) | {t_pem:.3} |\n| direct H* S_in H^T (eq. 4) | {t_dir:.3} |\n| ratio direct / PEM | {:.1} |", t_dir / t_pem);
    println!("\n| elements per span (fast path) | µs |\n|---|---|");
    for (ne, t) in &nes {
        println!("| {ne} | {t:.2} |");
    }
    println!("\n| 10 000-frequency sweep, all responses | ms |\n|---|---|");
    println!(
        "| serial | {:.1} |\n| parallel | {:.1} |\n| speed-up (median of pairs) | {speedup:.2} |",
        t_ser / 1e3,
        t_par / 1e3
    );
    println!(
        "\n| the serial sweep's kernels compiled for | ms |\n|---|---|\n| the baseline (SSE2) | {:.1} |\n| AVX2{} | {:.1} |\n| speed-up (median of pairs; results bit-identical) | {isa_speedup:.2} |",
        t_base * 1e3,
        if avx2 { "" } else { " (not on this processor: the baseline again)" },
        t_avx * 1e3
    );
    println!(
        "\n| eight cases over speed (whole scenario runs) | ms |\n|---|---|\n| serial | {:.0} |\n| parallel | {:.0} |\n| speed-up (median of pairs) | {c_speedup:.2} |",
        c_ser * 1e3,
        c_par * 1e3
    );
    println!("\n| two threads sharing only the model, against one (this machine's ceiling, measured beside each sweep pair) | {ceiling:.2} |\n|---|---|\n| the sweep's speed-up over that round's ceiling (median) | {of_ceiling:.2} |\n| a loop of pure arithmetic of the serial sweep's duration on two threads against one, in the same rounds | {arith:.2} |");
    println!(
        "\n| the time domain (fixed contact, 20 m margins, h = 1/16000 s) | |\n|---|---|\n| one Newmark step | {t_step:.2} µs |\n| steps per second | {:.0} |\n| a Monte Carlo sample of {} s after {} s | {:.0} ms |\n| a 60 s record after 2 s (extrapolated per simulated second) | {record_60s:.1} s |",
        1e6 / t_step,
        mc.duration_s,
        mc.warm_up_s,
        t_sample * 1e3
    );
}
