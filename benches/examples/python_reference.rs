//! The crate's own numbers for the Python package's tests and its overhead benchmark
//! (`python/tests/`, `python/bench/psd_overhead.py`), printed as one JSON object on standard
//! output, every float as Rust's shortest representation that reads back to the same `f64`:
//!
//! - `"sigma"`: σ of the paper's scenario (`Scenario::paper().run`, in parallel), by the keys
//!   of `summary.json`'s `"std"` (`car_body_acceleration_m_s2`, …);
//! - `"transfer"`: `[re, im]` of the transfer matrix entries `H[row][wheel]` of the paper's
//!   model at ω = 2π·10 rad/s, for rows 0 (car-body bounce), 10 (wheelset-1 force) and 14
//!   (rail under wheelset 1), wheel 0 and 3: keys `"ROW,WHEEL"`;
//! - with `--time N`: `"sweep_10000_serial_ms"`, the median over N repetitions of the serial
//!   10 000-frequency PSD sweep of every response (`benches/common`'s `sweep`, the workload of
//!   `cargo bench -p railvib-benches -- sweep_10000_frequencies/serial`), and
//!   `"sweep_10000_serial_cpu_ms"`, the median of the CPU time the thread spent on it (Linux's
//!   `/proc/thread-self/schedstat`; `null` elsewhere): on a machine shared with other work the
//!   wall time varies with the load, the thread's CPU time much less.
//!
//! Run: `cargo run --release -p railvib-benches --example python_reference [-- --time 20]`.
#[path = "../common/mod.rs"]
mod workloads;
use railvib::c64;
use railvib::study::run::sigma_key;
use railvib::track::TrackParams;
use std::time::Instant;

/// The median of a sample.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The CPU time this thread has run, ns (the first field of `/proc/thread-self/schedstat`).
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() -> Result<(), railvib::Error> {
    railvib::single_threaded_blas();
    let args: Vec<String> = std::env::args().collect();
    let reps: Option<usize> = args
        .iter()
        .position(|a| a == "--time")
        .and_then(|i| args.get(i + 1))
        .and_then(|n| n.parse().ok());
    let run = railvib::study::Scenario::paper().run::<c64>(true, &|_, _| {})?;
    let sigma: Vec<String> = run
        .stds()
        .iter()
        .map(|(n, s)| format!("\"{}\": {s:?}", sigma_key(n)))
        .collect();
    let model = workloads::paper_model(&TrackParams::default())?;
    let h = model.transfer(2.0 * std::f64::consts::PI * 10.0)?.h;
    let mut entries = Vec::new();
    for row in [0usize, 10, 14] {
        for wheel in [0usize, 3] {
            let z: c64 = h[[row, wheel]];
            entries.push(format!("\"{row},{wheel}\": [{:?}, {:?}]", z.re, z.im));
        }
    }
    let mut out = format!(
        "{{\"sigma\": {{{}}}, \"transfer\": {{{}}}",
        sigma.join(", "),
        entries.join(", ")
    );
    if let Some(n) = reps {
        let f = railvib::stats::log_grid(0.5, 1000.0, 10_000);
        let (mut wall, mut cpu) = (Vec::new(), Vec::new());
        for _ in 0..n.max(1) {
            let (t, c) = (Instant::now(), thread_cpu_ns());
            std::hint::black_box(workloads::sweep(&model, &f, false)?);
            wall.push(t.elapsed().as_secs_f64() * 1e3);
            if let (Some(a), Some(b)) = (c, thread_cpu_ns()) {
                cpu.push(b.saturating_sub(a) as f64 * 1e-6);
            }
        }
        let cpu = (!cpu.is_empty()).then(|| median(cpu));
        out.push_str(&format!(
            ", \"sweep_10000_serial_ms\": {:?}, \"sweep_10000_serial_cpu_ms\": {}",
            median(wall),
            cpu.map_or("null".to_string(), |c| format!("{c:?}"))
        ));
    }
    out.push('}');
    println!("{out}");
    Ok(())
}
