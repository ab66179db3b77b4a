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
