//! Fig. 8 of Lu et al. (2008): car-body and bogie acceleration and wheel-1 force PSDs for track
//! loss angles ν = 0.1, 0.2, 0.3 (hysteretic damping of the whole track cell, eq. 16) at
//! V = 100 km/h.
//!
//! Writes `fig8_psd.csv` and `fig8{a_body,b_bogie,c_force}.svg` into `--out DIR`; with `--json`
//! the standard output is one JSON object `{"0.1": {…σ…}, "0.2": …, "0.3": …}`.
mod common;
use railvib::coupled::CoupledModel;
use railvib::irregularity::PaperComposite;
use railvib::paper::figures::{write_curves, Curves, Sigmas, FIG6_RESPONSES};
use railvib::stats::defaults::{F_MAX_HZ, F_MIN_HZ, SPEED};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::{c64, Result};

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    let vehicle = VehicleParams::default();
    let f_hz = common::grid(args, &vehicle, &[SPEED]);
    let mut curves = Vec::new();
    for nu in [0.1, 0.2, 0.3] {
        let track = TrackParams::default().with_loss_angle(nu); // rad
        let model = CoupledModel::<c64>::new(&vehicle, &track, 0.5 * track.sleeper_spacing)?;
        let psds = model
            .psd(&PaperComposite::new(), SPEED, &f_hz, &FIG6_RESPONSES)?
            .psds;
        let sigmas = Sigmas::from_psds(&psds, F_MIN_HZ, F_MAX_HZ);
        curves.push(Curves {
            value: nu,
            psds,
            sigmas,
        });
    }
    if args.json {
        let items: Vec<String> = curves
            .iter()
            .map(|c| format!("\"{}\": {}", c.value, c.sigmas.to_json()))
            .collect();
        println!("{{{}}}", items.join(", "));
        return Ok(());
    }
    write_curves(&args.out, "fig8", "Fig. 8", "nu", &curves)?;
    for c in &curves {
        let s = c.sigmas;
        println!(
            "nu = {}: body {:.4} m/s^2, bogie-1 {:.4} m/s^2, wheel-1 {:.0} N",
            c.value, s.body_acc_std_m_s2, s.bogie1_acc_std_m_s2, s.wheel1_force_std_n
        );
    }
    println!("wrote {}", args.out.join("fig8_psd.csv").display());
    Ok(())
}
