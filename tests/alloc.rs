//! The per-frequency inner loop of the fast path makes no heap allocation: a counting global
//! allocator sees none while 2000 frequencies are computed into preallocated buffers. The same
//! allocator follows the bytes a thread holds, for the peak memory of a Monte Carlo run.
use railvib::c64;
use railvib::coupled::{CoupledModel, Response, OUTPUTS};
use railvib::irregularity::PaperComposite;
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // bytes allocated less bytes freed by this thread while it follows them (its own flag: the
    // allocation count above is global and another test reads it), and the peak since reset
    static FOLLOWED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static HELD: std::cell::Cell<(isize, isize)> = const { std::cell::Cell::new((0, 0)) };
}

/// Follows `delta` bytes on this thread's account when it follows them.
fn hold(delta: isize) {
    if FOLLOWED.try_with(|c| c.get()).unwrap_or(false) {
        let _ = HELD.try_with(|h| {
            let (now, peak) = h.get();
            h.set((now + delta, peak.max(now + delta)));
        });
    }
}

thread_local! {
    // Only allocations made by the thread that runs the sweep count: the test harness's own
    // threads (output capture, timing) allocate at times of their choosing.
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTED.try_with(|c| c.get()).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        hold(l.size() as isize);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        hold(-(l.size() as isize));
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fast_sweep_allocates_nothing_per_frequency() {
    let t = TrackParams::default();
    let m = CoupledModel::<c64>::new(&VehicleParams::default(), &t, 0.27).unwrap();
    let speed = 100.0 / 3.6;
    let f: Vec<f64> = (0..2000).map(|i| 0.5 + 0.5 * i as f64).collect();
    let mut out = vec![vec![0.0; f.len()]; OUTPUTS];
    let spectrum = PaperComposite::new();
    COUNTED.with(|c| c.set(true));
    let before = ALLOCS.load(Ordering::SeqCst);
    let swept = m.psd_into(&spectrum, speed, &f, &mut out);
    let after = ALLOCS.load(Ordering::SeqCst);
    COUNTED.with(|c| c.set(false));
    assert!(swept.unwrap().is_empty(), "the kernel declined a frequency");
    assert_eq!(
        after - before,
        0,
        "{} allocations in the sweep",
        after - before
    );
    assert!(out[0].iter().all(|v| v.is_finite() && *v > 0.0));
    // the allocation-free buffers hold what `CoupledModel::psd` returns (displacement and
    // wheelset-force rows per rad/s), to rounding
    let resp: Vec<Response> = (0..10)
        .map(Response::Displacement)
        .chain((0..4).map(Response::WheelsetForce))
        .chain((0..4).map(Response::RailDisplacement))
        .collect();
    let every: Vec<f64> = f.iter().copied().step_by(97).collect();
    let p = m.psd(&spectrum, speed, &every, &resp).unwrap().psds;
    for (row, psd) in p.iter().enumerate() {
        for (k, v) in psd.values.iter().enumerate() {
            let o = out[row][97 * k];
            assert!(
                (o - v).abs() <= 1e-12 * v.abs(),
                "row {row}, f = {} Hz: {o} vs {v}",
                every[k]
            );
        }
    }
    // and the counter does count: one Vec is one allocation
    COUNTED.with(|c| c.set(true));
    let v: Vec<u8> = Vec::with_capacity(10);
    COUNTED.with(|c| c.set(false));
    assert!(ALLOCS.load(Ordering::SeqCst) > after);
    drop(v);
}

/// The peak bytes this thread holds while `f` runs (beyond what it held before).
fn peak_bytes<T>(f: impl FnOnce() -> T) -> (T, isize) {
    HELD.with(|h| h.set((0, 0)));
    FOLLOWED.with(|c| c.set(true));
    let out = f();
    FOLLOWED.with(|c| c.set(false));
    (out, HELD.with(|h| h.get().1))
}

/// A Monte Carlo run's memory does not grow with the duration beyond its profile: for records
/// of 20 s and 120 s (64 000 and 384 000 steps, fixed contact, serial), the run's peak bytes
/// exceed the peak of drawing its profile alone (which the run holds whole, 32 bytes a step,
/// and whose FFTs need more while it is drawn) by at most 6 MB — the first sample's record (at
/// most `MAX_RECORD_ROWS` rows of 64 bytes, 3.2 MB) and one Welch segment of seven responses
/// (8192 steps, 0.5 MB, its FFT's buffers as much again) — and by no more at 120 s than at
/// 20 s (1 MB of slack for the record's last doubling). Holding the record and the series, as
/// the run did, added 120 bytes a step: 46 MB at 120 s.
#[test]
fn monte_carlo_memory_does_not_grow_with_the_duration() {
    use railvib::time::{FixedContact, MonteCarlo};
    let track = TrackParams {
        damping: railvib::track::Damping::Viscous,
        ..TrackParams::default()
    };
    let speed = 100.0 / 3.6;
    let h = 1.0 / 3200.0;
    let sys = FixedContact::new(&VehicleParams::default(), &track, 0.27, 20.0, speed, h).unwrap();
    let spectrum = PaperComposite::new();
    let lags = sys.lags();
    let extra: Vec<isize> = [20.0, 120.0]
        .iter()
        .map(|&duration_s| {
            let mc = MonteCarlo {
                band_hz: (2.0, 200.0),
                duration_s,
                warm_up_s: 0.5,
                samples: 1,
                seed: 3,
            };
            let spec = mc.profile_spec(h, speed);
            let shifts: Vec<f64> = lags.iter().map(|t| t * speed).collect();
            let (profile, drawn) = peak_bytes(|| {
                railvib::profile::sample_shifted(&spectrum, &spec, 3, 0, &shifts).unwrap()
            });
            drop(profile);
            let (r, run) = peak_bytes(|| mc.run(&sys, &spectrum, false, &|_, _| {}).unwrap());
            assert!(r.std.iter().all(|s| s.is_finite() && *s > 0.0));
            assert!(r.first.len() <= railvib::time::MAX_RECORD_ROWS);
            run - drawn
        })
        .collect();
    assert!(
        extra[1] <= extra[0] + 1_000_000,
        "beyond the profile: {} bytes at 20 s, {} at 120 s",
        extra[0],
        extra[1]
    );
    assert!(
        extra.iter().all(|&e| e <= 6_000_000),
        "beyond the profile: {extra:?} bytes"
    );
}
