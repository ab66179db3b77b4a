//! Fig. 5 of Lu et al. (2008): the rail's point receptance at mid-span of the infinite periodic
//! track with hysteretic damping ν = 0.2, 0.5 … 200 Hz.
//!
//! The receptance is the rail's displacement under a unit harmonic force at the same point: the
//! loaded cell is solved with the semi-infinite track on each side as the dynamic stiffnesses
//! P_b and P_a of its waves (eqs 11, 14).
//!
//! Writes `fig5_receptance.csv` and `fig5_receptance.svg` into `--out DIR`.
mod common;
use railvib::paper::figures::{uniform_hz, write_fig5, ReceptanceRow};
use railvib::track::{Track, TrackParams};
use railvib::{c64, Result};
use std::f64::consts::PI;

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    let params = TrackParams::default(); // Table 2, ν = 0.2
    let track = Track::<c64>::new(&params)?;
    let mid_span = 0.5 * params.sleeper_spacing; // m from a sleeper
    let mut rows = Vec::new();
    for f_hz in uniform_hz(0.5, 200.0, 0.5) {
        let g = track.point_receptance(mid_span, 2.0 * PI * f_hz)?; // m/N, complex
        rows.push(ReceptanceRow {
            f_hz,
            abs_receptance_m_per_n: g.norm(),
            phase_rad: g.arg(),
        });
    }
    write_fig5(&args.out, &rows)?;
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
    Ok(())
}
