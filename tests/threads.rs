//! The public model types are `Send + Sync` (asserted at compile time), and one model shared by
//! several threads gives the same bits as one thread.
use railvib::coupled::{CoupledModel, Response, Transfer};
use railvib::irregularity::PaperComposite;
use railvib::track::{Track, TrackParams};
use railvib::vehicle::{Vehicle, VehicleParams};
use railvib::{c32, c64};

const fn send_sync<T: Send + Sync>() {}

const _: () = {
    send_sync::<CoupledModel<c64>>();
    send_sync::<CoupledModel<c32>>();
    send_sync::<railvib::coupled::PsdSweep>();
    send_sync::<railvib::coupled::Plan>();
    send_sync::<railvib::coupled::rail::SymplecticRail<c64>>();
    send_sync::<Track<c64>>();
    send_sync::<Vehicle>();
    send_sync::<Transfer<c64>>();
    send_sync::<railvib::periodic::PeriodicCell<c64>>();
    send_sync::<railvib::study::scenario::Scenario>();
    send_sync::<railvib::study::RunResult>();
    send_sync::<railvib::study::Sweep>();
    send_sync::<railvib::study::SweepFile>();
    send_sync::<railvib::track::fem::FemTrack<c64>>();
    send_sync::<railvib::coupled::filon::Variances>();
    send_sync::<railvib::Error>();
};

#[test]
fn a_model_shared_by_threads_gives_the_same_bits() {
    let m =
        CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27).unwrap();
    let f: Vec<f64> = (1..=200).map(|i| 0.5 * i as f64).collect();
    let resp = [Response::CAR_BODY_ACCELERATION, Response::WheelForce(0)];
    let sp = PaperComposite::new();
    let one = m.psd(&sp, 100.0 / 3.6, &f, &resp).unwrap();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|_| s.spawn(|| m.psd(&sp, 100.0 / 3.6, &f, &resp).unwrap()))
            .collect();
        for h in handles {
            let other = h.join().unwrap();
            for (a, b) in one.psds.iter().zip(&other.psds) {
                assert!(a
                    .values
                    .iter()
                    .zip(&b.values)
                    .all(|(x, y)| x.to_bits() == y.to_bits()));
            }
        }
    });
}

/// The σ quadrature shared by threads gives the bits of one thread, and its own parallel mode
/// gives the bits of its serial one.
#[test]
fn the_quadrature_shared_by_threads_gives_the_same_bits() {
    use railvib::coupled::filon::{variances, BandVariance};
    let m =
        CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27).unwrap();
    let sp = PaperComposite::new();
    let bands = [
        BandVariance::new(Response::CAR_BODY_ACCELERATION, 0.5, 1000.0),
        BandVariance::new(Response::WheelForce(0), 0.5, 1000.0),
        BandVariance::new(Response::WheelForce(0), 20.0, 80.0),
    ];
    let one = variances(&m, &sp, 100.0 / 3.6, &bands, 0.5, false).unwrap();
    let par = variances(&m, &sp, 100.0 / 3.6, &bands, 0.5, true).unwrap();
    assert_eq!(one, par);
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..3)
            .map(|_| s.spawn(|| variances(&m, &sp, 100.0 / 3.6, &bands, 0.5, true).unwrap()))
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), one);
        }
    });
}

/// The parallel sweeps (the caller and its helpers claiming chunks of 128 frequencies) give the
/// bits of the serial ones, in frequency order, outside any thread pool and nested in a user's
/// rayon pool of three threads (where the helpers are that pool's jobs).
#[test]
fn parallel_sweeps_give_the_serial_bits_in_order_alone_and_nested() {
    let m =
        CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27).unwrap();
    // 1000 frequencies: eight chunks, the last one short
    let f: Vec<f64> = (1..=1000).map(|i| 0.9 * i as f64).collect();
    let resp = [Response::CAR_BODY_ACCELERATION, Response::WheelForce(3)];
    let sp = PaperComposite::new();
    let bits = |t: &[Transfer<c64>]| -> Vec<(u64, u64, u64)> {
        t.iter()
            .flat_map(|t| {
                t.h.iter()
                    .map(|h| (t.omega.to_bits(), h.re.to_bits(), h.im.to_bits()))
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let psd_bits = |p: &railvib::coupled::PsdSweep| -> Vec<u64> {
        p.psds
            .iter()
            .flat_map(|p| p.values.iter().map(|v| v.to_bits()))
            .collect()
    };
    let sweep = railvib::coupled::sweep::psds;
    let transfers = railvib::coupled::sweep::transfers;
    let serial_t = transfers(&m, &f, false, &|_, _| {}).unwrap();
    let serial_p = sweep(&m, &sp, 30.0, &f, &resp, false, &|_, _| {}).unwrap();
    assert_eq!(serial_t.len(), 1000);
    assert!(serial_t
        .iter()
        .zip(&f)
        .all(|(t, &fk)| t.omega.to_bits() == (2.0 * std::f64::consts::PI * fk).to_bits()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    for nested in [false, true] {
        let run = || {
            (
                transfers(&m, &f, true, &|_, _| {}).unwrap(),
                sweep(&m, &sp, 30.0, &f, &resp, true, &|_, _| {}).unwrap(),
            )
        };
        let (t, p) = if nested { pool.install(run) } else { run() };
        assert_eq!(bits(&t), bits(&serial_t), "transfers, nested {nested}");
        assert_eq!(psd_bits(&p), psd_bits(&serial_p), "PSDs, nested {nested}");
    }
    // the case map keeps the cases' order
    let items: Vec<usize> = (0..37).collect();
    let want: Vec<usize> = items.iter().map(|i| i * 3).collect();
    assert_eq!(railvib::coupled::sweep::map(&items, true, |i| i * 3), want);
    assert_eq!(
        pool.install(|| railvib::coupled::sweep::map(&items, true, |i| i * 3)),
        want
    );
}

/// Progress counts every frequency once: serially each call counts up, in parallel the counts
/// are distinct, and both end at (total, total) — by frequency for transfers, by chunk of 128
/// for PSD sweeps (each count the chunk's size more than one before it).
#[test]
fn progress_counts_every_frequency_once() {
    use std::sync::Mutex;
    let m =
        CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27).unwrap();
    let f: Vec<f64> = (1..=300).map(|i| 1.7 * i as f64).collect();
    let sp = PaperComposite::new();
    for parallel in [false, true] {
        let calls = Mutex::new(Vec::new());
        let record = |d: usize, n: usize| calls.lock().unwrap().push((d, n));
        railvib::coupled::sweep::transfers(&m, &f, parallel, &record).unwrap();
        let mut t = calls.lock().unwrap().split_off(0);
        if !parallel {
            assert!(t.windows(2).all(|w| w[0].0 < w[1].0), "{t:?}");
        }
        t.sort_unstable();
        let want: Vec<(usize, usize)> = (1..=300).map(|d| (d, 300)).collect();
        assert_eq!(t, want, "transfers, parallel {parallel}");
        railvib::coupled::sweep::psds(
            &m,
            &sp,
            30.0,
            &f,
            &[Response::CAR_BODY_ACCELERATION],
            parallel,
            &record,
        )
        .unwrap();
        let mut p = calls.lock().unwrap().split_off(0);
        if !parallel {
            assert!(p.windows(2).all(|w| w[0].0 < w[1].0), "{p:?}");
        }
        p.sort_unstable();
        assert!(p.iter().all(|&(_, n)| n == 300), "{p:?}");
        // the counts after each chunk: its size added to what was done, in whichever order the
        // chunks (128, 128 and 44 frequencies) finished
        let mut sizes: Vec<usize> = p
            .iter()
            .scan(0, |before, &(d, _)| {
                let s = d - *before;
                *before = d;
                Some(s)
            })
            .collect();
        sizes.sort_unstable();
        assert_eq!(sizes, [44, 128, 128], "PSDs, parallel {parallel}: {p:?}");
        if !parallel {
            assert_eq!(p, [(128, 300), (256, 300), (300, 300)]);
        }
    }
}
