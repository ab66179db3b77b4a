//! Reproduces Lu, Kennedy, Williams, Lin, J. Sound Vib. 317 (2008) 236–249: every figure (4–9)
//! into one folder, and `summary.md`, which sets every statement of Section 6 beside what the
//! library gives, with a verdict.
//!
//! - Fig. 4: propagation constants of the undamped track (eqs 12–13);
//! - Fig. 5: rail receptance at mid-span, ν = 0.2 (eqs 14–16);
//! - Fig. 6: PSDs at 100 km/h, symplectic and FEM, and the three σ beside the paper's;
//! - Fig. 7: rigid against coupled track at 160 km/h; Fig. 8: ν = 0.1, 0.2, 0.3;
//! - Fig. 9: 120, 160, 250 km/h and the sweep 80–250 km/h with peaks A and B;
//! - the sensitivity of the three σ to the readings the paper leaves implicit.
//!
//! Writes into `--out DIR` (default `target/figures`). With `--json` the standard output is
//! exactly one JSON object with the three σ of Fig. 6 (symplectic).
mod common;
use railvib::c64;
use railvib::figures::{self, PaperCase, Sigmas};
use railvib::summary::PaperResults;

fn main() {
    let args = common::args();
    if args.json {
        let (_, s) = common::or_fail(figures::fig6_symplectic::<c64>(&PaperCase::default()));
        println!("{}", s.to_json());
        return;
    }
    let r = common::or_fail(PaperResults::compute::<c64>());
    let out = &args.out;
    common::or_fail(figures::write_fig4(out, &r.fig4));
    common::or_fail(figures::write_fig5(out, &r.fig5));
    common::or_fail(figures::write_fig6(
        out,
        &[
            ("symplectic".into(), &r.fig6_symplectic.0),
            ("fem".into(), &r.fig6_fem.0),
        ],
    ));
    common::or_fail(figures::write_fig7(out, &r.fig7.0, &r.fig7.1));
    common::or_fail(figures::write_curves(out, "fig8", "Fig. 8", "nu", &r.fig8));
    common::or_fail(figures::write_fig9_sweep(out, &r.fig9));
    let three: Vec<_> = r
        .fig9
        .iter()
        .filter(|c| [120.0, 160.0, 250.0].contains(&c.value))
        .cloned()
        .collect();
    common::or_fail(figures::write_curves(
        out, "fig9", "Fig. 9", "V_kmh", &three,
    ));

    let mut md = r.markdown();
    md.push_str("\n## Fig. 6 standard deviations (V = 100 km/h, nu = 0.2, 0.5-1000 Hz)\n\n");
    md.push_str("| response | paper | railvib (symplectic) | railvib (FEM, 20 m) | difference to paper |\n|---|---|---|---|---|\n");
    let names = [
        "car-body acceleration (m/s^2)",
        "bogie-1 acceleration (m/s^2)",
        "wheel-1 force per wheel (kN)",
    ];
    let scale = [1.0, 1.0, 1e-3];
    for k in 0..3 {
        let (p, o, f) = (
            Sigmas::PAPER.as_array()[k],
            r.fig6_symplectic.1.as_array()[k],
            r.fig6_fem.1.as_array()[k],
        );
        md.push_str(&format!(
            "| {} | {:.4} | {:.4} | {:.4} | {:+.2} % |\n",
            names[k],
            p * scale[k],
            o * scale[k],
            f * scale[k],
            100.0 * (o - p) / p
        ));
    }
    md.push_str(
        "\n## Sensitivity of the three sigmas to the readings the paper leaves implicit\n\n",
    );
    md.push_str("| reading | body (m/s^2) | bogie 1 (m/s^2) | wheel 1 (kN) |\n|---|---|---|---|\n");
    for row in common::or_fail(figures::sensitivity::<c64>(&PaperCase::default())) {
        let a = row.sigmas.as_array();
        md.push_str(&format!(
            "| {} | {:.4} | {:.4} | {:.3} |\n",
            row.reading,
            a[0],
            a[1],
            a[2] * 1e-3
        ));
    }
    common::or_fail(railvib::output::write_atomic(
        &out.join("summary.md"),
        md.as_bytes(),
    ));
    println!("{md}");
    println!("wrote figures and summary.md into {}", out.display());
}
