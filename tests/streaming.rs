//! What a Monte Carlo sample accumulates as it is stepped (its mean squares, its Welch
//! estimate, its kept record) against the same statistics computed afterwards, on their own,
//! from the record: `profile::welch` on the whole record and the mean of its squares. And the
//! switch of the vector-instruction copies (`railvib::isa`).

use railvib::profile::welch;
use railvib::time::{FixedContact, MonteCarlo, MAX_RECORD_ROWS};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// One sample of the paper's vehicle on the viscous track at 100 km/h, band 2–50 Hz, time step
/// 1/800 s, recorded for `duration_s` after 0.5 s.
fn one_sample(duration_s: f64) -> (railvib::time::MonteCarloResult, f64) {
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let speed = 100.0 / 3.6;
    let band = (2.0, 50.0);
    let mc = MonteCarlo {
        band_hz: band,
        duration_s,
        warm_up_s: 0.5,
        samples: 1,
        seed: 5,
    };
    let sys = FixedContact::new(&v, &track, 0.27, 30.0, speed, 1.0 / (16.0 * band.1)).unwrap();
    let spectrum = railvib::irregularity::PaperComposite::new();
    let r = mc.run(&sys, &spectrum, false, &|_, _| {}).unwrap();
    (r, sys.time_step())
}

/// A record of every step (8 240 recorded steps, not a whole number of half segments: the tail
/// that fills no segment is left out by both): the Welch estimate accumulated segment by
/// segment as the sample runs is `profile::welch` on the whole record, bit for bit, on the same
/// frequencies; each σ is the root of the record's mean square (the same sums in the same
/// order: bit for bit); the record's times are `(n + 1) h` from the first recorded step.
#[test]
fn the_running_statistics_are_those_of_the_record() {
    let (r, h) = one_sample(10.3);
    let recorded = r.first.len();
    assert_eq!(
        recorded,
        (10.8 / h).ceil() as usize - (0.5 / h).round() as usize
    );
    // the segment length from the first Welch frequency, 2π / (segment h)
    let segment = (2.0 * PI / (r.psd_omega[0] * h)).round() as usize;
    assert_eq!(
        segment, 2048,
        "4 s at 800 Hz, rounded down to a power of two"
    );
    assert!(recorded % (segment / 2) != 0);
    for k in 0..7 {
        let column: Vec<f64> = r.first.iter().map(|(_, y)| y[k]).collect();
        let (omega, s) = welch(&column, h, segment).unwrap();
        // the frequencies are `j · 2π/(segment h)` on one side and `2π j/(segment h)` on the
        // other: equal to the last bits (2 ulps asserted), not bit for bit
        assert_eq!(
            omega.len(),
            r.psd_omega.len(),
            "response {k}: the Welch frequencies"
        );
        for (j, (a, b)) in omega.iter().zip(&r.psd_omega).enumerate() {
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b,
                "frequency {j}: {a} against {b}"
            );
        }
        for (j, (p, want)) in r.psd_samples[0].iter().zip(&s).enumerate() {
            assert_eq!(
                p[k], *want,
                "response {k}, frequency {j}: running Welch = Welch on the record"
            );
        }
        let ms = column.iter().map(|y| y * y).sum::<f64>() / recorded as f64;
        assert_eq!(
            r.std[k],
            ms.sqrt(),
            "response {k}: σ = the record's root mean square"
        );
    }
    let warm = (0.5 / h).round() as usize;
    for (i, (t, _)) in r.first.iter().enumerate() {
        assert_eq!(*t, (warm + i + 1) as f64 * h, "row {i}: its time");
    }
}

/// A record longer than `MAX_RECORD_ROWS` keeps every `k`-th step, `k` = recorded steps /
/// `MAX_RECORD_ROWS` rounded up (here 2: 50 400 recorded steps, 25 200 rows), from the first
/// recorded step; the statistics still use every step (σ is not the root mean square of the
/// kept rows, which see half the steps).
#[test]
fn a_long_record_keeps_every_kth_step() {
    let (r, h) = one_sample(63.0);
    let warm = (0.5 / h).round() as usize;
    let recorded = (63.5 / h).ceil() as usize - warm;
    assert!(recorded > MAX_RECORD_ROWS && recorded <= 2 * MAX_RECORD_ROWS);
    assert_eq!(r.first.len(), recorded.div_ceil(2));
    for (i, (t, _)) in r.first.iter().enumerate().step_by(997) {
        assert_eq!(
            *t,
            (warm + 2 * i + 1) as f64 * h,
            "row {i}: every second step"
        );
    }
    let kept = r.first.iter().map(|(_, y)| y[3] * y[3]).sum::<f64>() / r.first.len() as f64;
    assert_ne!(
        r.std[3],
        kept.sqrt(),
        "σ uses every step, not the kept rows"
    );
    assert!(
        (r.std[3] / kept.sqrt() - 1.0).abs() < 0.05,
        "and is close to theirs"
    );
}

/// `set_vector_extensions` turns the AVX2 copies off and on for the process, and
/// `baseline_only` forbids them on its thread only while it runs (restored on return and when
/// its closure panics). Results do not depend on the switch (bit-identical copies, a property
/// test), so flipping it here cannot disturb the tests running beside this one.
#[test]
fn the_vector_extension_switch_and_its_restore() {
    use railvib::isa::{baseline_only, set_vector_extensions, vector_extensions};
    #[cfg(target_arch = "x86_64")]
    let has = std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let has = false;
    assert_eq!(vector_extensions(), has);
    set_vector_extensions(false);
    let off = vector_extensions();
    set_vector_extensions(true);
    assert!(!off, "forbidden for the process");
    assert_eq!(vector_extensions(), has, "allowed again");
    assert!(!baseline_only(vector_extensions));
    assert_eq!(vector_extensions(), has, "restored on return");
    let caught = std::panic::catch_unwind(|| baseline_only(|| panic!("inside")));
    assert!(caught.is_err());
    assert_eq!(vector_extensions(), has, "restored when the closure panics");
    // another thread is not forbidden by this thread's baseline_only
    let other = baseline_only(|| std::thread::spawn(vector_extensions).join().unwrap());
    assert_eq!(other, has);
}
