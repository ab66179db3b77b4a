//! Monte Carlo against PEM, the full version: the paper's vehicle, track (viscous damping,
//! referenced at 50 Hz) and spectrum at 100 km/h, fixed contact, linear, over the paper's band
//! 0.5–1000 Hz; a table of σ ± standard error beside PEM on the same model and band.
//!
//! `--quick` runs a short version (2–200 Hz, 4 samples of 4 s: a smoke test); `--json` prints
//! one JSON object `{response: {"monte_carlo", "standard_error", "pem"}}`. The full run is 8
//! samples of 60 s at 16 000 steps per second (about a minute per sample and core).
mod common;
use railvib::coupled::filon::{variances, BandVariance};
use railvib::coupled::CoupledModel;
use railvib::irregularity::PaperComposite;
use railvib::time::{FixedContact, MonteCarlo, SIMULATED, SIMULATED_RESPONSES};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;

fn main() {
    let args = common::args();
    railvib::single_threaded_blas();
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let vehicle = VehicleParams::default();
    let speed = railvib::stats::defaults::SPEED;
    let (band, duration, samples) = if args.quick {
        ((2.0, 200.0), 4.0, 4)
    } else {
        (
            (
                railvib::stats::defaults::F_MIN_HZ,
                railvib::stats::defaults::F_MAX_HZ,
            ),
            60.0,
            8,
        )
    };
    let spectrum = PaperComposite::new();
    let sys = common::or_fail(FixedContact::new(
        &vehicle,
        &track,
        0.27,
        railvib::track::fem::DEFAULT_MARGIN,
        speed,
        1.0 / (16.0 * band.1),
    ));
    let mc = MonteCarlo {
        band_hz: band,
        duration_s: duration,
        warm_up_s: 2.0,
        samples,
        seed: 2008,
    };
    let r = common::or_fail(mc.run(&sys, &spectrum, true, &|d, n| {
        eprint!("\rsample {d}/{n}");
    }));
    eprintln!();
    let model = common::or_fail(CoupledModel::<railvib::c64>::new(&vehicle, &track, 0.27));
    let bands: Vec<BandVariance> = SIMULATED_RESPONSES
        .iter()
        .map(|&resp| BandVariance::new(resp, band.0, band.1))
        .collect();
    let pem = common::or_fail(variances(&model, &spectrum, speed, &bands, 0.5, true));
    if args.json {
        let obj: serde_json::Map<String, serde_json::Value> = SIMULATED
            .iter()
            .enumerate()
            .map(|(k, name)| {
                (
                    name.to_string(),
                    serde_json::json!({
                        "monte_carlo": r.std[k],
                        "standard_error": r.std_standard_error[k],
                        "pem": pem.values[k].sqrt(),
                    }),
                )
            })
            .collect();
        println!("{}", serde_json::Value::Object(obj));
        return;
    }
    println!(
        "Monte Carlo ({samples} samples of {duration} s, band {}–{} Hz) against PEM\n",
        band.0, band.1
    );
    println!("| response | Monte Carlo σ ± standard error | PEM σ | difference / standard error |");
    println!("|---|---|---|---|");
    for (k, name) in SIMULATED.iter().enumerate() {
        let p = pem.values[k].sqrt();
        println!(
            "| {name} | {:.5} ± {:.5} | {:.5} | {:+.2} |",
            r.std[k],
            r.std_standard_error[k],
            p,
            (r.std[k] - p) / r.std_standard_error[k]
        );
    }
}
