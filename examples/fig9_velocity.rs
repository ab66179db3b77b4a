//! Fig. 9 of Lu et al. (2008): the PSDs at V = 120, 160, 250 km/h, and a finer speed sweep of
//! the two low-frequency car-body peaks (`fig9_sweep.csv`).
//!
//! The transfer matrices do not depend on speed, so they are computed once on a grid fine
//! enough for the slowest speed; each speed then only re-applies PEM: its own lags `t_j = d_j/V`
//! and its own temporal PSD `S_r(ω/V)/V` (eq. 9).
//!
//! Writes `fig9_psd.csv`, `fig9{a_body,b_bogie,c_force}.svg` and `fig9_sweep.csv` into
//! `--out DIR`.
mod common;
use railvib::coupled::{psd_from_transfers, sweep, CoupledModel};
use railvib::irregularity::PaperComposite;
use railvib::paper::figures::{
    track_body_peaks, write_curves, write_fig9_sweep, Curves, Sigmas, FIG6_RESPONSES,
};
use railvib::paper::summary::PaperResults;
use railvib::stats::defaults::{F_MAX_HZ, F_MIN_HZ};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::{c64, Result};

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    let (vehicle, track) = (VehicleParams::default(), TrackParams::default());
    let model = CoupledModel::<c64>::new(&vehicle, &track, 0.5 * track.sleeper_spacing)?;
    let speeds_kmh = PaperResults::sweep_speeds();
    let speeds: Vec<f64> = speeds_kmh.iter().map(|v| v / 3.6).collect(); // m/s
    let f_hz = common::grid(args, &vehicle, &speeds);
    let transfers = sweep::transfers(&model, &f_hz, true, &|_, _| {})?; // once, in parallel
    let mut family = Vec::new();
    for (&kmh, &v) in speeds_kmh.iter().zip(&speeds) {
        let psds = psd_from_transfers(
            &transfers,
            &model.lags(v),
            &PaperComposite::new(),
            v,
            &FIG6_RESPONSES,
        )?;
        let sigmas = Sigmas::from_psds(&psds, F_MIN_HZ, F_MAX_HZ);
        family.push(Curves {
            value: kmh,
            psds,
            sigmas,
        });
    }
    write_fig9_sweep(&args.out, &family)?;
    let three: Vec<Curves> = family
        .iter()
        .filter(|c| [120.0, 160.0, 250.0].contains(&c.value))
        .cloned()
        .collect();
    write_curves(&args.out, "fig9", "Fig. 9", "V_kmh", &three)?;
    for p in track_body_peaks(&family) {
        println!(
            "{:>5} km/h: peak A {:?}, peak B {:?}",
            p.speed_kmh,
            p.a.map(|x| x.0),
            p.b.map(|x| x.0)
        );
    }
    println!("wrote {}", args.out.join("fig9_sweep.csv").display());
    Ok(())
}
