//! Fig. 8 of Lu et al. (2008): car-body and bogie acceleration PSDs for track loss angles
//! ν = 0.1, 0.2, 0.3 (eq. 16) at V = 100 km/h.
//!
//! Writes `fig8_psd.csv` and `fig8{a_body,b_bogie,c_force}.svg` into `--out DIR`.
mod common;
use railvib::c64;
use railvib::paper::figures;

fn main() {
    let args = common::args();
    let curves = common::or_fail(figures::fig8_damping::<c64>(&args.case(), &[0.1, 0.2, 0.3]));
    common::or_fail(figures::write_curves(
        &args.out, "fig8", "Fig. 8", "nu", &curves,
    ));
    for c in &curves {
        let s = c.sigmas;
        println!(
            "nu = {}: body {:.4} m/s^2, bogie-1 {:.4} m/s^2, wheel-1 {:.0} N",
            c.value, s.body_acc_std_m_s2, s.bogie1_acc_std_m_s2, s.wheel1_force_std_n
        );
    }
    println!("wrote {}", args.out.join("fig8_psd.csv").display());
}
