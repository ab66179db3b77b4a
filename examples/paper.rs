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
//! exactly one JSON object with the three σ of Fig. 6 (symplectic); `--quick` computes on a
//! coarse grid (a smoke test: the numbers are not converged).
mod common;
use railvib::c64;
use railvib::paper::figures;

fn main() {
    let args = common::args();
    if args.json {
        let railvib::paper::figures::Spectra { psds: _, sigmas: s } =
            common::or_fail(figures::fig6_symplectic::<c64>(&args.case()));
        println!("{}", s.to_json());
        return;
    }
    let md = common::or_fail(railvib::paper::summary::write_paper_for::<c64>(
        &args.out,
        &args.case(),
    ));
    println!("{md}");
    println!("wrote figures and summary.md into {}", args.out.display());
}
