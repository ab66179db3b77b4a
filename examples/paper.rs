//! Reproduces Lu, Kennedy, Williams, Lin, J. Sound Vib. 317 (2008) 236–249.
//!
//! - Fig. 4: propagation constants of the undamped track (eqs 12–13);
//! - Fig. 5: rail receptance at mid-span, ν = 0.2 (eqs 14–16);
//! - Fig. 6 and its three standard deviations (V = 100 km/h, ν = 0.2, 0.5–1000 Hz; eqs 9, 25–29),
//!   beside the paper's 0.1125 m/s², 0.4010 m/s², 18.76 kN, and their sensitivity to the
//!   readings the paper leaves implicit.
//!
//! Writes CSV and SVG files into `--out DIR` (default `target/figures`). With `--json` the
//! standard output is exactly one JSON object with the three σ.
mod common;
use railvib::figures::{self, PaperCase, Sigmas};
use railvib::{c64, track::TrackParams};

fn main() {
    let args = common::args();
    let case = PaperCase::default();
    let (psds, s) = common::or_fail(figures::fig6_symplectic::<c64>(&case));
    if args.json {
        println!("{}", s.to_json());
        return;
    }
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
    common::or_fail(figures::write_fig6(&args.out, &[("symplectic", &psds)]));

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
    println!("# railvib: Lu, Kennedy, Williams, Lin (2008)\n");
    println!("## Figs 4-5\n");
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
    println!("\n## Fig. 6: standard deviations (V = 100 km/h, nu = 0.2, 0.5-1000 Hz)\n");
    println!("| response | paper | railvib | difference |");
    println!("|---|---|---|---|");
    let names = [
        "car-body acceleration (m/s^2)",
        "bogie-1 acceleration (m/s^2)",
        "wheel-1 force per wheel (kN)",
    ];
    let scale = [1.0, 1.0, 1e-3];
    for k in 0..3 {
        let (p, o) = (Sigmas::PAPER.as_array()[k], s.as_array()[k]);
        println!(
            "| {} | {:.4} | {:.4} | {:+.2} % |",
            names[k],
            p * scale[k],
            o * scale[k],
            100.0 * (o - p) / p
        );
    }
    println!("\n## Sensitivity to the readings the paper leaves implicit\n");
    println!("| reading | body (m/s^2) | bogie 1 (m/s^2) | wheel 1 (kN) |");
    println!("|---|---|---|---|");
    for r in common::or_fail(figures::sensitivity::<c64>(&case)) {
        let a = r.sigmas.as_array();
        println!(
            "| {} | {:.4} | {:.4} | {:.3} |",
            r.reading,
            a[0],
            a[1],
            a[2] * 1e-3
        );
    }
    println!("\nwrote CSV and SVG files into {}", args.out.display());
}
