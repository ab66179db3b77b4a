//! Reproduces the paper: Lu, Kennedy, Williams, Lin, J. Sound Vib. 317 (2008) 236–249.
//!
//! So far: Fig. 4 (propagation constants of the undamped track, eqs 12–13) and Fig. 5 (rail
//! receptance at mid-span, ν = 0.2, eqs 14–16). Writes CSV and SVG files into `--out DIR`
//! (default `target/figures`).
mod common;
use railvib::{c64, figures, track::TrackParams};

fn main() {
    let args = common::args();
    let track = TrackParams::default();
    let f4 = common::or_fail(figures::fig4_propagation::<c64>(
        &track,
        &figures::uniform_hz(0.5, 100.0, 0.5),
    ));
    common::or_fail(figures::write_fig4(&args.out, &f4));
    let f5 = common::or_fail(figures::fig5_receptance::<c64>(
        &track,
        &figures::uniform_hz(0.5, 200.0, 0.5),
    ));
    common::or_fail(figures::write_fig5(&args.out, &f5));
    let band: Vec<_> = f4
        .iter()
        .filter(|r| (r.abs_mu2 - 1.0).abs() < 1e-9)
        .collect();
    let peak = f5
        .iter()
        .max_by(|a, b| {
            a.abs_receptance_m_per_n
                .total_cmp(&b.abs_receptance_m_per_n)
        })
        .expect("non-empty");
    println!("# railvib: Lu et al. (2008), Figs 4-5\n");
    println!("| statement | paper | railvib |");
    println!("|---|---|---|");
    println!(
        "| Fig. 4: band where abs(mu2) = 1 | 45-65 Hz | {:.1}-{:.1} Hz |",
        band.first().map_or(f64::NAN, |r| r.f_hz),
        band.last().map_or(f64::NAN, |r| r.f_hz)
    );
    println!(
        "| Fig. 5: track resonance | a little above 40 Hz | {:.1} Hz ({:.3e} m/N) |",
        peak.f_hz, peak.abs_receptance_m_per_n
    );
    println!("\nwrote CSV files into {}", args.out.display());
}
