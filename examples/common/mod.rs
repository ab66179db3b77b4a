//! Shared argument handling for the examples: `--out DIR` (default `target/figures`),
//! `--json` and `--quick` (a coarse frequency grid, for smoke tests: the numbers are not
//! converged).
#![allow(dead_code)]

use std::path::PathBuf;

pub struct Args {
    pub out: PathBuf,
    pub json: bool,
    pub quick: bool,
}

impl Args {
    /// The paper's case, on a coarse grid with `--quick`.
    pub fn case(&self) -> railvib::study::Scenario {
        let case = railvib::study::Scenario::paper();
        if self.quick {
            case.with_grid_density(0.02)
        } else {
            case
        }
    }
}

/// The frequency grid (Hz) on which σ converges for this vehicle at the speeds `speeds` (m/s):
/// geometric, refined at the spectrum's breakpoints and fine enough for the ripple
/// `V / (2l_c + 2l_t)` that the wheelsets' time lags put on the PSDs. With `--quick`, a coarse
/// grid (density 0.02 instead of 0.5): a smoke test, not converged.
pub fn grid(args: &Args, vehicle: &railvib::vehicle::VehicleParams, speeds: &[f64]) -> Vec<f64> {
    use railvib::stats::{breakpoints_hz, converged_grid, defaults};
    let spectrum = railvib::irregularity::PaperComposite::new();
    let slowest = speeds.iter().copied().fold(f64::INFINITY, f64::min);
    let breaks: Vec<f64> = speeds
        .iter()
        .flat_map(|&v| breakpoints_hz(&spectrum, v))
        .collect();
    let density = if args.quick {
        0.02
    } else {
        defaults::GRID_DENSITY
    };
    converged_grid(
        defaults::F_MIN_HZ,
        defaults::F_MAX_HZ,
        slowest / vehicle.wheel_distances()[3],
        &breaks,
        density,
    )
}

pub fn args() -> Args {
    let mut out = PathBuf::from("target/figures");
    let mut json = false;
    let mut quick = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(d) => out = PathBuf::from(d),
                None => fail("--out needs a folder"),
            },
            "--json" => json = true,
            "--quick" => quick = true,
            "-h" | "--help" => {
                println!(
                    "options: --out DIR (default target/figures), --json, --quick (coarse grid)"
                );
                std::process::exit(0);
            }
            other => fail(&format!("unknown argument `{other}` (try --help)")),
        }
    }
    Args { out, json, quick }
}

pub fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

pub fn or_fail<T>(r: railvib::Result<T>) -> T {
    r.unwrap_or_else(|e| fail(&e.to_string()))
}
