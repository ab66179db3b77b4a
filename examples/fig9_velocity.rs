//! Fig. 9 of Lu et al. (2008): the influence of speed, ν = 0.2 — body, bogie and force PSDs at
//! V = 120, 160, 250 km/h, and the sweep V = 80, 90, …, 250 km/h with peaks A and B of the body
//! PSD (Fig. 9(a)).
//!
//! Writes `fig9_psd.csv`, `fig9{a_body,b_bogie,c_force}.svg` and `fig9_sweep.csv`
//! (`speed_kmh,body_std_m_s2,bogie1_std_m_s2,wheel1_force_std_n,peak_a_hz,peak_b_hz`) into
//! `--out DIR`.
mod common;
use railvib::c64;
use railvib::paper::figures;
use railvib::paper::summary::PaperResults;

fn main() {
    let args = common::args();
    let case = args.case();
    let sweep = common::or_fail(figures::fig9_velocity::<c64>(
        &case,
        &PaperResults::sweep_speeds(),
    ));
    common::or_fail(figures::write_fig9_sweep(&args.out, &sweep));
    let three: Vec<_> = sweep
        .iter()
        .filter(|c| [120.0, 160.0, 250.0].contains(&c.value))
        .cloned()
        .collect();
    common::or_fail(figures::write_curves(
        &args.out, "fig9", "Fig. 9", "V_kmh", &three,
    ));
    for p in figures::track_body_peaks(&sweep) {
        println!(
            "{:>5} km/h: peak A {:?}, peak B {:?}",
            p.speed_kmh,
            p.a.map(|x| x.0),
            p.b.map(|x| x.0)
        );
    }
    println!("wrote {}", args.out.join("fig9_sweep.csv").display());
}
