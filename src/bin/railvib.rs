//! `railvib`: random vibration of a vehicle on a track, from a scenario file.
//!
//! ```text
//! railvib run SCENARIO --out DIR            summary.json, psd.csv, pictures
//! railvib track SCENARIO --out DIR          propagation.csv, receptance.csv
//! railvib sweep SCENARIO --set KEY=SPEC … --out DIR   sweep.csv, cases in parallel
//! railvib paper --out DIR                   every figure of the paper and summary.md
//! ```
//! SPEC is `a:b:step` (inclusive), `v1,v2,…`, or one value. Errors go to stderr as one line;
//! the exit code is non-zero and nothing is written.
use clap::{Parser, Subcommand};
use railvib::c64;
use railvib::study::scenario::{run_responses, Scenario};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "railvib",
    version,
    about = "Random vibration of coupled vehicle-track systems (Lu, Kennedy, Williams, Lin 2008 and beyond)"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scenario: summary.json, psd.csv (one-sided, per Hz) and SVG pictures.
    Run {
        /// Scenario file (TOML); every key optional.
        scenario: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Compute frequencies one after another instead of in parallel.
        #[arg(long)]
        serial: bool,
    },
    /// The track alone: propagation constants and point receptances on the scenario's grid.
    Track {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// A grid of cases from --set KEY=SPEC (SPEC: a:b:step, v1,v2,…, or one value), in parallel.
    Sweep {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// A swept key, e.g. excitation.speed_kmh=80:250:10 or track.loss_angle=0.1,0.2,0.3.
        #[arg(long = "set", required = true)]
        sets: Vec<String>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// One case after another instead of in parallel.
        #[arg(long)]
        serial: bool,
    },
    /// Reproduce the paper: every figure (4–9) and summary.md.
    Paper {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    railvib::single_threaded_blas();
    match run(cli) {
        Ok(msg) => {
            println!("{msg}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("railvib: error: {}", e.to_string().replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn bar(total: usize, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
    {
        b.set_style(style.progress_chars("=> "));
    }
    b.set_message(what.to_string());
    b
}

fn run(cli: Cli) -> railvib::Result<String> {
    match cli.cmd {
        Cmd::Run {
            scenario,
            out,
            serial,
        } => {
            let sc = Scenario::from_file(&scenario)?;
            let b = bar(sc.grid().len(), "frequencies");
            let r = sc.run::<c64>(!serial, &|d, _| b.set_position(d as u64))?;
            b.finish_and_clear();
            r.write(&out)?;
            let s = r.summary_json();
            Ok(format!(
                "car-body acceleration sigma {:.4} m/s^2, bogie-1 {:.4} m/s^2, wheel-1 force {:.0} N, Sperling Wz {:.2}; wrote {}",
                s["std"]["car_body_acceleration_m_s2"].as_f64().unwrap_or(f64::NAN),
                s["std"]["bogie1_acceleration_m_s2"].as_f64().unwrap_or(f64::NAN),
                s["std"]["wheel1_force_n"].as_f64().unwrap_or(f64::NAN),
                s["ride"]["sperling_wz_vertical"].as_f64().unwrap_or(f64::NAN),
                out.join("summary.json").display()
            ))
        }
        Cmd::Track { scenario, out } => {
            let sc = Scenario::from_file(&scenario)?;
            let t = railvib::paper::figures::track_tables::<c64>(&sc.track, &sc.grid())?;
            railvib::study::output::write_csv(
                &out.join("propagation.csv"),
                &["f_hz", "mu1_re", "mu1_im", "mu2_re", "mu2_im"],
                &t.propagation,
            )?;
            railvib::study::output::write_csv(
                &out.join("receptance.csv"),
                &[
                    "f_hz",
                    "mid_span_re",
                    "mid_span_im",
                    "over_sleeper_re",
                    "over_sleeper_im",
                ],
                &t.receptance,
            )?;
            Ok(format!(
                "wrote {} and {}",
                out.join("propagation.csv").display(),
                out.join("receptance.csv").display()
            ))
        }
        Cmd::Sweep {
            scenario,
            sets,
            out,
            serial,
        } => sweep(&scenario, &sets, &out, !serial),
        Cmd::Paper { out } => {
            railvib::paper::summary::write_paper::<c64>(&out)?;
            Ok(format!(
                "wrote every figure and {}",
                out.join("summary.md").display()
            ))
        }
    }
}

fn parse_spec(key: &str, spec: &str) -> railvib::Result<Vec<f64>> {
    let bad = |r: &str| railvib::Error::Scenario {
        file: "--set".into(),
        key: key.into(),
        reason: r.into(),
        line: None,
    };
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("`{s}` is not a number")))
    };
    if let Some((a, rest)) = spec.split_once(':') {
        let (b, step) = rest
            .split_once(':')
            .ok_or_else(|| bad("a range is a:b:step"))?;
        let (a, b, step) = (num(a)?, num(b)?, num(step)?);
        if !(step > 0.0 && b >= a) || (b - a) / step > 1e5 {
            return Err(bad(
                "a range a:b:step needs b >= a, step > 0 and at most 1e5 values",
            ));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        Ok((0..=n).map(|i| a + i as f64 * step).collect())
    } else {
        spec.split(',').map(num).collect()
    }
}

fn sweep(scenario: &Path, sets: &[String], out: &Path, parallel: bool) -> railvib::Result<String> {
    let base = Scenario::from_file(scenario)?;
    let mut axes: Vec<(String, Vec<f64>)> = Vec::new();
    for s in sets {
        let (k, v) = s.split_once('=').ok_or_else(|| railvib::Error::Scenario {
            file: "--set".into(),
            key: s.clone(),
            reason: "expected KEY=SPEC, e.g. excitation.speed_kmh=80:250:10".into(),
            line: None,
        })?;
        axes.push((k.trim().to_string(), parse_spec(k.trim(), v)?));
    }
    // every case, validated before anything is computed
    let mut cases: Vec<(Vec<f64>, Scenario)> = vec![(vec![], base.clone())];
    for (k, vals) in &axes {
        let mut next = Vec::new();
        for (vs, sc) in &cases {
            for &v in vals {
                let mut vs2 = vs.clone();
                vs2.push(v);
                next.push((vs2, sc.with(k, v)?));
            }
        }
        cases = next;
    }
    let b = bar(cases.len(), "cases");
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results = railvib::coupled::sweep::map(&cases, parallel, |(_, sc)| {
        let r = sc.run::<c64>(false, &|_, _| {});
        b.set_position(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) as u64 + 1);
        r
    });
    b.finish_and_clear();
    let mut header: Vec<String> = axes.iter().map(|(k, _)| k.clone()).collect();
    let stds = [
        "car_body_acceleration",
        "bogie1_acceleration",
        "bogie2_acceleration",
        "wheel1_force",
        "wheel2_force",
        "wheel3_force",
        "wheel4_force",
    ];
    for s in stds {
        header.push(format!(
            "{s}_{}",
            if s.ends_with("force") { "n" } else { "m_s2" }
        ));
    }
    header.push("sperling_wz".into());
    header.push("iso2631_wk_rms_m_s2".into());
    let names: Vec<&str> = run_responses().iter().map(|r| r.1).collect();
    let mut rows = Vec::new();
    for ((vals, _), r) in cases.iter().zip(results) {
        let r = r?;
        let all = r.stds();
        let mut row = vals.clone();
        for s in stds {
            let i = names.iter().position(|n| *n == s).expect("known response");
            row.push(all[i].1);
        }
        row.push(railvib::indices::sperling_index(&r.psds[0]));
        row.push(railvib::indices::iso2631_weighted_rms(&r.psds[0]));
        rows.push(row);
    }
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    railvib::study::output::write_csv(&out.join("sweep.csv"), &h, &rows)?;
    Ok(format!(
        "{} cases; wrote {}",
        rows.len(),
        out.join("sweep.csv").display()
    ))
}
