//! What PEM's assumptions cost, by Monte Carlo on one model (the paper's vehicle and track,
//! viscous damping referenced at 50 Hz, linear Hertz spring unless said):
//!
//! 1. **Moving against fixed contact** (paper spectrum, band 2–200 Hz): the wheels running
//!    along the discretely supported rail (sleeper passing at V/l, the moving static load)
//!    against the vehicle standing while the irregularity passes (PEM's assumption), at 100,
//!    200 and 300 km/h; the same profiles in both modes (paired samples). Reported: σ of the
//!    car-body acceleration and of wheels 1 and 2's forces (the leading and the trailing
//!    wheelset of the front bogie) in each mode, and the mean Welch PSD of wheel 1's force over
//!    V/l ± 10 % moving / fixed.
//! 2. **Hertz against linear contact** on a rough track (FRA grade 3, band 2–500 Hz, fixed
//!    contact points), at 200 and 300 km/h: the fraction of time wheel 1 is off the rail under
//!    Hertz's law, the fraction its linear force would pull (negative total), and the Gaussian
//!    estimate `Φ(−P₀/σ)` from PEM's σ; σ of wheel 1's force under each law and PEM's.
//!
//! 4 samples of 2 s (case 1) and 4 s (case 2) after 0.5 s of warm-up, 16 steps per period of
//! the band's top, seeds 2008 (case 1) and 2009 (case 2): about 20 s on two cores. `--json`
//! prints `{"moving": [{"speed_kmh", "sleeper_passing_hz", "fixed": {...}, "moving": {...},
//! "sleeper_passing_psd_ratio"}],
//! "hertz": [{"speed_kmh", "hertz_loss_fraction", "linear_pull_fraction", "gaussian_estimate",
//! "hertz_std_n", "linear_std_n", "pem_std_n"}]}`; the README's tables are this example's
//! output, and a test runs it and checks them.
mod common;
use railvib::coupled::filon::{variances, BandVariance};
use railvib::coupled::{CoupledModel, Response};
use railvib::irregularity::{Fra, IrregularitySpectrum, PaperComposite};
use railvib::time::{
    ContactLaw, ContactOptions, ContactSystem, CoupledSimulation, FixedContact, MonteCarlo,
    MonteCarloResult, Motion,
};
use railvib::track::{fem::DEFAULT_MARGIN, Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use serde_json::json;

const OFFSET: f64 = 0.27;

fn monte_carlo(
    sys: &dyn CoupledSimulation,
    spectrum: &dyn IrregularitySpectrum,
    band: (f64, f64),
    duration_s: f64,
    seed: u64,
) -> MonteCarloResult {
    let mc = MonteCarlo {
        band_hz: band,
        duration_s,
        warm_up_s: 0.5,
        samples: 4,
        seed,
    };
    common::or_fail(mc.run(sys, spectrum, true, &|_, _| {}))
}

/// The ensemble's mean Welch PSD of response `k` over `[lo, hi]` Hz (per rad/s).
fn band_mean(r: &MonteCarloResult, k: usize, lo: f64, hi: f64) -> f64 {
    let mean = r.psd_mean();
    let tau = 2.0 * std::f64::consts::PI;
    let vals: Vec<f64> = r
        .psd_omega
        .iter()
        .zip(&mean)
        .filter(|(w, _)| (lo..=hi).contains(&(**w / tau)))
        .map(|(_, p)| p[k])
        .collect();
    vals.iter().sum::<f64>() / vals.len().max(1) as f64
}

fn main() {
    let args = common::args();
    railvib::single_threaded_blas();
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let vehicle = VehicleParams::default();
    let p0 = vehicle.static_wheel_load();

    // 1. moving against fixed contact
    let band = (2.0, 200.0);
    let h = 1.0 / (16.0 * band.1);
    let duration = 2.0;
    let paper = PaperComposite::new();
    let mut moving_rows = Vec::new();
    for kmh in [100.0, 200.0, 300.0] {
        let speed = kmh / 3.6;
        let fixed = common::or_fail(FixedContact::new(
            &vehicle,
            &track,
            OFFSET,
            DEFAULT_MARGIN,
            speed,
            h,
        ));
        let steps = ((0.5 + duration) / h).ceil();
        let moving = common::or_fail(ContactSystem::new(
            &vehicle,
            &track,
            &ContactOptions {
                first_wheel_offset: OFFSET,
                margin: DEFAULT_MARGIN,
                speed,
                time_step: h,
                law: ContactLaw::Linear,
                motion: Motion::Moving {
                    travel_m: steps * h * speed,
                    track_length_m: 0.0,
                },
            },
        ));
        let rf = monte_carlo(&fixed, &paper, band, duration, 2008);
        let rm = monte_carlo(&moving, &paper, band, duration, 2008);
        let vl = speed / track.sleeper_spacing;
        let ratio = band_mean(&rm, 3, 0.9 * vl, 1.1 * vl) / band_mean(&rf, 3, 0.9 * vl, 1.1 * vl);
        eprintln!("moving against fixed at {kmh} km/h: done");
        moving_rows.push(json!({
            "speed_kmh": kmh,
            "sleeper_passing_hz": vl,
            "fixed": {"car_body_acceleration_m_s2": rf.std[0], "wheel1_force_n": rf.std[3], "wheel2_force_n": rf.std[4]},
            "moving": {"car_body_acceleration_m_s2": rm.std[0], "wheel1_force_n": rm.std[3], "wheel2_force_n": rm.std[4]},
            "sleeper_passing_psd_ratio": ratio,
        }));
    }

    // 2. Hertz against linear contact on a rough track
    let band = (2.0, 500.0);
    let h = 1.0 / (16.0 * band.1);
    let duration = 4.0;
    let fra = common::or_fail(Fra::new(3));
    let mut hertz_rows = Vec::new();
    for kmh in [200.0, 300.0] {
        let speed = kmh / 3.6;
        let make = |law| {
            common::or_fail(ContactSystem::new(
                &vehicle,
                &track,
                &ContactOptions {
                    first_wheel_offset: OFFSET,
                    margin: DEFAULT_MARGIN,
                    speed,
                    time_step: h,
                    law,
                    motion: Motion::Fixed,
                },
            ))
        };
        let rh = monte_carlo(&make(ContactLaw::Hertz), &fra, band, duration, 2009);
        let rl = monte_carlo(&make(ContactLaw::Linear), &fra, band, duration, 2009);
        let model = common::or_fail(CoupledModel::<railvib::c64>::new(&vehicle, &track, OFFSET));
        let pem = common::or_fail(variances(
            &model,
            &fra,
            speed,
            &[BandVariance::new(Response::WheelForce(0), band.0, band.1)],
            0.5,
            true,
        ));
        // Response::WheelForce is per wheel, as the simulation's wheel forces
        let pem_std = pem.values[0].sqrt();
        eprintln!("Hertz against linear at {kmh} km/h: done");
        hertz_rows.push(json!({
            "speed_kmh": kmh,
            "hertz_loss_fraction": rh.loss_of_contact_fraction[0],
            "linear_pull_fraction": rl.loss_of_contact_fraction[0],
            "gaussian_estimate": railvib::indices::force_stats(pem_std, p0).unloading_probability,
            "hertz_std_n": rh.std[3],
            "linear_std_n": rl.std[3],
            "pem_std_n": pem_std,
        }));
    }
    let out = json!({"moving": moving_rows, "hertz": hertz_rows});
    if args.json {
        println!("{out}");
        return;
    }
    println!("Moving against fixed contact (paper spectrum, 2–200 Hz, 4 × 2 s, linear contact)\n");
    println!("| speed | V/l | car body σ fixed → moving (m/s²) | wheel 1 force σ fixed → moving (N) | wheel 2 force σ fixed → moving (N) | wheel-1 force PSD at V/l ± 10 %, moving / fixed |");
    println!("|---|---|---|---|---|---|");
    for r in &moving_rows {
        println!(
            "| {} km/h | {:.1} Hz | {:.4} → {:.4} | {:.0} → {:.0} | {:.0} → {:.0} | {:.2} |",
            r["speed_kmh"],
            r["sleeper_passing_hz"].as_f64().unwrap_or(0.0),
            r["fixed"]["car_body_acceleration_m_s2"]
                .as_f64()
                .unwrap_or(0.0),
            r["moving"]["car_body_acceleration_m_s2"]
                .as_f64()
                .unwrap_or(0.0),
            r["fixed"]["wheel1_force_n"].as_f64().unwrap_or(0.0),
            r["moving"]["wheel1_force_n"].as_f64().unwrap_or(0.0),
            r["fixed"]["wheel2_force_n"].as_f64().unwrap_or(0.0),
            r["moving"]["wheel2_force_n"].as_f64().unwrap_or(0.0),
            r["sleeper_passing_psd_ratio"].as_f64().unwrap_or(0.0),
        );
    }
    println!(
        "\nHertz against linear contact (FRA grade 3, 2–500 Hz, fixed contact, 4 × 4 s), wheel 1\n"
    );
    println!("| speed | off the rail, Hertz | linear force < 0 | Gaussian Φ(−P₀/σ_PEM) | σ Hertz / linear / PEM (N) |");
    println!("|---|---|---|---|---|");
    for r in &hertz_rows {
        println!(
            "| {} km/h | {:.4} | {:.4} | {:.4} | {:.0} / {:.0} / {:.0} |",
            r["speed_kmh"],
            r["hertz_loss_fraction"].as_f64().unwrap_or(0.0),
            r["linear_pull_fraction"].as_f64().unwrap_or(0.0),
            r["gaussian_estimate"].as_f64().unwrap_or(0.0),
            r["hertz_std_n"].as_f64().unwrap_or(0.0),
            r["linear_std_n"].as_f64().unwrap_or(0.0),
            r["pem_std_n"].as_f64().unwrap_or(0.0),
        );
    }
}
