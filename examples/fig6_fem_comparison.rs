//! Fig. 6 of Lu et al. (2008): the PSDs of car-body and bogie acceleration and of the wheel-1 –
//! rail force at 100 km/h, by the symplectic infinite track and by the paper's verification, a
//! finite clamped FEM track reaching 20 m beyond the outer wheelsets; and their σ.
//!
//! The vehicle (Table 1) sits on the track (Table 2) with wheelset 1 at mid-span; the same
//! model is solved with the two track models, on the same grid, under the irregularity of
//! eq. 30 reaching the four wheelsets with their time lags (PEM, eqs 9 and 29).
//!
//! Writes `fig6_psd.csv` and `fig6{a_body,b_bogie,c_force}.svg` into `--out DIR`; with `--json`
//! the standard output is exactly one JSON object `{"symplectic": {…}, "fem": {…}}`.
mod common;
use railvib::coupled::{CoupledModel, TrackModel};
use railvib::irregularity::PaperComposite;
use railvib::paper::figures::{write_fig6, Sigmas, FIG6_RESPONSES};
use railvib::stats::defaults::{F_MAX_HZ, F_MIN_HZ, SPEED};
use railvib::track::{fem::DEFAULT_MARGIN, TrackParams};
use railvib::vehicle::VehicleParams;
use railvib::{c64, Result};

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    let (vehicle, track) = (VehicleParams::default(), TrackParams::default());
    let symplectic = CoupledModel::<c64>::new(&vehicle, &track, 0.5 * track.sleeper_spacing)?;
    let fem = symplectic.clone().with_track_model(TrackModel::Fem {
        margin: DEFAULT_MARGIN,
    })?;
    let f_hz = common::grid(args, &vehicle, &[SPEED]);
    let spectrum = PaperComposite::new(); // eq. 30
    let ps = symplectic
        .psd(&spectrum, SPEED, &f_hz, &FIG6_RESPONSES)?
        .psds;
    let pf = fem.psd(&spectrum, SPEED, &f_hz, &FIG6_RESPONSES)?.psds;
    let (ss, sf) = (
        Sigmas::from_psds(&ps, F_MIN_HZ, F_MAX_HZ),
        Sigmas::from_psds(&pf, F_MIN_HZ, F_MAX_HZ),
    );
    if args.json {
        println!(
            "{{\"symplectic\": {}, \"fem\": {}}}",
            ss.to_json(),
            sf.to_json()
        );
        return Ok(());
    }
    write_fig6(
        &args.out,
        &[("symplectic".into(), &ps), ("fem".into(), &pf)],
    )?;
    println!("| sigma | symplectic | FEM (20 m margins) | relative difference |");
    println!("|---|---|---|---|");
    let names = [
        "car-body acc (m/s^2)",
        "bogie-1 acc (m/s^2)",
        "wheel-1 force (N)",
    ];
    for ((name, a), b) in names.iter().zip(ss.as_array()).zip(sf.as_array()) {
        println!("| {name} | {a:.6} | {b:.6} | {:.1e} |", (b - a) / a);
    }
    println!("wrote {}", args.out.join("fig6_psd.csv").display());
    Ok(())
}
