//! The per-frequency inner loop of the fast path makes no heap allocation: a counting global
//! allocator sees none while 2000 frequencies are computed into preallocated buffers.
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
    // Only allocations made by the thread that runs the sweep count: the test harness's own
    // threads (output capture, timing) allocate at times of their choosing.
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTED.try_with(|c| c.get()).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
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
