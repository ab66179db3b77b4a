//! Fig. 5 of Lu et al. (2008): rail receptance at the middle of a cell under a unit harmonic
//! force at the same point, track loss angle ν = 0.2 (eqs 14–16), f = 0.5 … 200 Hz.
//!
//! Writes `fig5_receptance.csv` (`f_hz,abs_receptance_m_per_n,phase_rad`) and
//! `fig5_receptance.svg` into `--out DIR` (default `target/figures`).
mod common;
use railvib::{c64, paper::figures, track::TrackParams};

fn main() {
    let args = common::args();
    let f = figures::uniform_hz(0.5, 200.0, 0.5);
    let rows = common::or_fail(figures::fig5_receptance::<c64>(&TrackParams::default(), &f));
    common::or_fail(figures::write_fig5(&args.out, &rows));
    let peak = rows
        .iter()
        .max_by(|a, b| {
            a.abs_receptance_m_per_n
                .total_cmp(&b.abs_receptance_m_per_n)
        })
        .map_or(f64::NAN, |r| r.f_hz);
    println!(
        "wrote {} (resonance at {peak} Hz)",
        args.out.join("fig5_receptance.csv").display()
    );
}
