//! Fig. 7 of Lu et al. (2008): car-body acceleration and wheel–rail force PSDs of the traditional
//! rigid-track model against the coupled (symplectic) model, V = 160 km/h, ν = 0.2.
//!
//! Writes `fig7_psd.csv`, `fig7a_body.svg`, `fig7b_force.svg` into `--out DIR`.
mod common;
use railvib::c64;
use railvib::paper::figures::{self, PaperCase};

fn main() {
    let args = common::args();
    let case = PaperCase {
        speed: 160.0 / 3.6,
        ..args.case()
    };
    let (c, r) = common::or_fail(figures::fig7_rigid::<c64>(&case));
    common::or_fail(figures::write_fig7(&args.out, &c, &r));
    println!(
        "force PSD peak: coupled {:.1} Hz, rigid {:.1} Hz; body sigma 0.5-20 Hz: coupled {:.4}, rigid {:.4} m/s^2",
        c[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
        r[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
        c[0].std_band(0.5, 20.0),
        r[0].std_band(0.5, 20.0)
    );
    println!("wrote {}", args.out.join("fig7_psd.csv").display());
}
