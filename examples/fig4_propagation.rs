//! Fig. 4 of Lu et al. (2008): moduli of the two right-going propagation constants μ1, μ2 of the
//! undamped periodic track (eqs 12–13), f = 0.5 … 100 Hz.
//!
//! The track is one periodic cell (a rail span on its pad, sleeper, ballast and subgrade); at each
//! frequency the cell's interior is condensed onto its two faces, the transfer matrix S(ω) is
//! formed, and its eigenvalues split into the waves that decay to the right (|μ| ≤ 1) and their
//! partners 1/μ. |μ| = 1 is a wave that propagates; |μ| < 1 one that decays.
//!
//! Writes `fig4_propagation.csv` (`f_hz,abs_mu1,abs_mu2`) and `fig4_propagation.svg` into
//! `--out DIR` (default `target/figures`).
mod common;
use railvib::paper::figures::{uniform_hz, write_fig4, PropagationRow};
use railvib::track::{Track, TrackParams};
use railvib::{c64, Result};
use std::f64::consts::PI;

fn main() {
    let args = common::args();
    common::or_fail(run(&args));
}

fn run(args: &common::Args) -> Result<()> {
    // Table 2 with no damping (ν = 0), one Euler–Bernoulli element per sleeper span
    let track = Track::<c64>::new(&TrackParams::default().with_loss_angle(0.0))?;
    let mut rows = Vec::new();
    for f_hz in uniform_hz(0.5, 100.0, 0.5) {
        // the two right-going |μ| of S(ω), ascending
        let mu = track.propagation_moduli(2.0 * PI * f_hz)?;
        rows.push(PropagationRow {
            f_hz,
            abs_mu1: mu[0],
            abs_mu2: mu[1],
        });
    }
    write_fig4(&args.out, &rows)?;
    let cut_on = rows.iter().find(|r| r.abs_mu1 > 1.0 - 1e-9).map(|r| r.f_hz);
    println!(
        "wrote {} (first propagating wave from {cut_on:?} Hz)",
        args.out.join("fig4_propagation.csv").display()
    );
    Ok(())
}
