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
    pub fn case(&self) -> railvib::paper::figures::PaperCase {
        let case = railvib::paper::figures::PaperCase::default();
        if self.quick {
            railvib::paper::figures::PaperCase {
                grid_density: 0.02,
                ..case
            }
        } else {
            case
        }
    }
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
