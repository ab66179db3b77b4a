//! Fig. 7 of Lu et al. (2008): car-body acceleration and wheel-1 – rail force PSDs at 160 km/h by
//! the coupled model and by the traditional rigid-track model (the rail does not move; the
//! wheels follow the irregularity through the contact springs alone).
//!
//! Writes `fig7_psd.csv` and `fig7{a_body,b_force}.svg` into `--out DIR`.
mod common;
use railvib::coupled::{CoupledModel, TrackModel};
use railvib::irregularity::PaperComposite;
use railvib::paper::figures::{write_fig7, FIG7_RESPONSES};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::{c64, Result};

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    let (vehicle, track) = (VehicleParams::default(), TrackParams::default());
    let speed = 160.0 / 3.6; // m/s
    let coupled = CoupledModel::<c64>::new(&vehicle, &track, 0.5 * track.sleeper_spacing)?;
    let rigid = coupled.clone().with_track_model(TrackModel::Rigid)?; // G = 0
    let f_hz = common::grid(args, &vehicle, &[speed]);
    let spectrum = PaperComposite::new();
    let c = coupled.psd(&spectrum, speed, &f_hz, &FIG7_RESPONSES)?.psds;
    let r = rigid.psd(&spectrum, speed, &f_hz, &FIG7_RESPONSES)?.psds;
    write_fig7(&args.out, &c, &r)?;
    println!(
        "force PSD peak: coupled {:.1} Hz, rigid {:.1} Hz; body sigma 0.5-20 Hz: coupled {:.4}, rigid {:.4} m/s^2",
        c[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
        r[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
        c[0].std_band(0.5, 20.0),
        r[0].std_band(0.5, 20.0)
    );
    println!("wrote {}", args.out.join("fig7_psd.csv").display());
    Ok(())
}
