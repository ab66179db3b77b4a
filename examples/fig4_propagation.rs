//! Fig. 4 of Lu et al. (2008): moduli of the two right-going propagation constants μ1, μ2 of the
//! undamped periodic track (eqs 12–13), f = 0.5 … 100 Hz.
//!
//! Writes `fig4_propagation.csv` (`f_hz,abs_mu1,abs_mu2`) and `fig4_propagation.svg` into
//! `--out DIR` (default `target/figures`).
mod common;
use railvib::{c64, paper::figures, track::TrackParams};

fn main() {
    let args = common::args();
    let f = figures::uniform_hz(0.5, 100.0, 0.5);
    let rows = common::or_fail(figures::fig4_propagation::<c64>(
        &TrackParams::default(),
        &f,
    ));
    common::or_fail(figures::write_fig4(&args.out, &rows));
    println!("wrote {}", args.out.join("fig4_propagation.csv").display());
}
