//! Fig. 6 of Lu et al. (2008): car-body and bogie-1 vertical acceleration PSDs and the wheel-1
//! wheel–rail force PSD at V = 100 km/h, ν = 0.2, by the symplectic method (eqs 12–29) and by the
//! finite clamped FEM track with 20 m margins (the paper's verification).
//!
//! Writes `fig6_psd.csv` and `fig6{a_body,b_bogie,c_force}.svg` into `--out DIR`. With `--json`
//! the standard output is exactly one JSON object `{"symplectic": {…}, "fem": {…}}`.
mod common;
use railvib::paper::figures;
use railvib::{c64, track::fem};

fn main() {
    let args = common::args();
    let case = args.case();
    let (ps, ss) = common::or_fail(figures::fig6_symplectic::<c64>(&case));
    let (pf, sf) = common::or_fail(figures::fig6_fem::<c64>(&case, fem::DEFAULT_MARGIN));
    if args.json {
        println!(
            "{{\"symplectic\": {}, \"fem\": {}}}",
            ss.to_json(),
            sf.to_json()
        );
        return;
    }
    common::or_fail(figures::write_fig6(
        &args.out,
        &[("symplectic".into(), &ps), ("fem".into(), &pf)],
    ));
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
}
