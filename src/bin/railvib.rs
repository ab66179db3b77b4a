//! `railvib`: random vibration of a vehicle on a track, from a scenario file.
//!
//! ```text
//! railvib run SCENARIO --out DIR            summary.json, psd.csv, pictures
//! railvib track SCENARIO --out DIR          propagation.csv, receptance.csv, fallbacks.csv
//! railvib sweep SCENARIO --set KEY=SPEC … --out DIR [--resume] [--shard K/N]
//!                                           sweep.csv (streamed), cases in parallel
//! railvib profile SCENARIO --length M [--seed S] [--spacing DX] --out DIR   profile.csv
//! railvib simulate SCENARIO --out DIR       Monte Carlo beside PEM: simulation.json, …
//! railvib paper --out DIR                   every figure of the paper and summary.md
//! ```
//! SPEC is `a:b:step` (inclusive), `v1,v2,…`, or one value. Errors go to stderr as one line;
//! the exit code is non-zero and nothing is written: every output path is checked before
//! anything is computed, a command's files are written all together or not at all, and one
//! command at a time writes into a folder (it holds the folder's `.railvib.lock`). A sweep
//! whose cases fail at run time writes every row (the failed ones NaN), lists the failures in
//! `sweep-errors.csv`, and exits non-zero.
use clap::{Parser, Subcommand};
use railvib::c64;
use railvib::coupled::Response;
use railvib::study::{check_outputs, OutputLock, Scenario, Sweep, SweepFile};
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
        /// Continue an interrupted sweep in the same folder (same scenario, --set and --shard)
        /// without recomputing its finished cases.
        #[arg(long)]
        resume: bool,
        /// Compute only part K of N (1-based) of the cases: contiguous, in order; the parts'
        /// files (sweep-K-of-N.csv, the header in part 1 only) concatenated in order are the
        /// whole sweep's sweep.csv.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// A sample of the scenario's irregularity: profile.csv (x_m, z_m), wavelengths V/f_max to
    /// V/f_min of the scenario's band at its speed.
    Profile {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Length of the profile, m.
        #[arg(long)]
        length: f64,
        /// Seed of the random phases (the same seed gives the same profile).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Spacing of the points, m (default: a quarter of the shortest wavelength).
        #[arg(long)]
        spacing: Option<f64>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Monte Carlo in the time domain beside PEM ([simulation]; needs [track] damping =
    /// "viscous"): simulation.json, psd_estimate.csv, time_history.csv.
    Simulate {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// One sample after another instead of in parallel.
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
            let lock = OutputLock::acquire(&out)?;
            check_outputs(&out, railvib::study::run::OUTPUT_FILES)?;
            if sc.vehicle_data.is_some() {
                let r = sc.run_vehicle::<c64>(!serial)?;
                for w in &r.warnings {
                    eprintln!("railvib: warning: {w}");
                }
                r.write(&out)?;
                lock.release();
                let shown: Vec<String> = r
                    .responses
                    .iter()
                    .zip(&r.std)
                    .take(3)
                    .map(|((n, u), (s, _))| format!("{n} sigma {s:.4e} {u}"))
                    .collect();
                return Ok(format!(
                    "{}; {} responses; wrote {}",
                    shown.join(", "),
                    r.responses.len(),
                    out.join("summary.json").display()
                ));
            }
            let b = bar(sc.grid().len(), "frequencies");
            let r = sc.run::<c64>(!serial, &|d, _| b.set_position(d as u64))?;
            b.finish_and_clear();
            for w in &r.warnings {
                eprintln!("railvib: warning: {w}");
            }
            r.write(&out)?;
            lock.release();
            let sigma = |resp| r.sigma(resp).unwrap_or(f64::NAN);
            Ok(format!(
                "car-body acceleration sigma {:.4} m/s^2, bogie-1 {:.4} m/s^2, wheel-1 force {:.0} N, Sperling Wz {:.2}; {}wrote {}",
                sigma(Response::CAR_BODY_ACCELERATION),
                sigma(Response::BOGIE1_ACCELERATION),
                sigma(Response::WheelForce(0)),
                r.sperling_wz(),
                if r.fallbacks.is_empty() {
                    String::new()
                } else {
                    format!("{} frequencies fell back from the two-dof kernel to LAPACK (see summary.json); ", r.fallbacks.len())
                },
                out.join("summary.json").display()
            ))
        }
        Cmd::Track { scenario, out } => {
            let sc = Scenario::from_file(&scenario)?;
            let lock = OutputLock::acquire(&out)?;
            check_outputs(&out, railvib::paper::figures::TrackTables::OUTPUT_FILES)?;
            let t = sc.track_tables::<c64>()?;
            t.write(&out)?;
            lock.release();
            let fell = if t.fallbacks.is_empty() {
                String::new()
            } else {
                format!(
                    " ({} frequencies fell back from cyclic reduction to the transfer matrix S, listed there)",
                    t.fallbacks.len()
                )
            };
            Ok(format!(
                "wrote {}, {} and {}{fell}",
                out.join("propagation.csv").display(),
                out.join("receptance.csv").display(),
                out.join("fallbacks.csv").display()
            ))
        }
        Cmd::Sweep {
            scenario,
            sets,
            out,
            serial,
            resume,
            shard,
        } => sweep(&scenario, &sets, &out, !serial, resume, shard.as_deref()),
        Cmd::Profile {
            scenario,
            length,
            seed,
            spacing,
            out,
        } => {
            let sc = Scenario::from_file(&scenario)?;
            let spec = sc.profile_spec(length, spacing)?;
            for w in sc.warnings() {
                eprintln!("railvib: warning: {w}");
            }
            let lock = OutputLock::acquire(&out)?;
            check_outputs(&out, railvib::study::profile::OUTPUT_FILES)?;
            let p = sc.profile(length, spacing, seed, 0)?;
            railvib::study::profile::write_profile(&out, &p)?;
            lock.release();
            let rms = (p.z.iter().map(|z| z * z).sum::<f64>() / p.z.len() as f64).sqrt();
            Ok(format!(
                "{} points every {:.4} m, wavelengths {:.4}-{:.4} m, rms {:.3e} m; wrote {}",
                p.z.len(),
                spec.spacing,
                spec.wavelength_min,
                spec.wavelength_max,
                rms,
                out.join("profile.csv").display()
            ))
        }
        Cmd::Simulate {
            scenario,
            out,
            serial,
        } => {
            let sc = Scenario::from_file(&scenario)?;
            for w in sc.warnings() {
                eprintln!("railvib: warning: {w}");
            }
            let lock = OutputLock::acquire(&out)?;
            check_outputs(
                &out,
                railvib::study::simulate::SimulationResult::OUTPUT_FILES,
            )?;
            let b = bar(sc.simulation.samples as usize, "samples");
            let r = sc.simulate(!serial, &|d, _| b.set_position(d as u64))?;
            b.finish_and_clear();
            r.write(&out)?;
            lock.release();
            for w in r.warnings() {
                eprintln!("railvib: warning: {w}");
            }
            let mc = &r.monte_carlo;
            Ok(format!(
                "{} samples: car-body acceleration sigma {:.4} +- {:.4} m/s^2 (PEM {:.4}), wheel-1 force {:.0} +- {:.0} N (PEM {:.0}); wrote {}",
                sc.simulation.samples,
                mc.std[0],
                mc.std_standard_error[0],
                r.pem_std[0],
                mc.std[3],
                mc.std_standard_error[3],
                r.pem_std[3],
                out.join("simulation.json").display()
            ))
        }
        Cmd::Paper { out } => {
            let lock = OutputLock::acquire(&out)?;
            check_outputs(&out, railvib::paper::summary::OUTPUT_FILES)?;
            railvib::paper::summary::write_paper::<c64>(&out)?;
            lock.release();
            Ok(format!(
                "wrote every figure and {}",
                out.join("summary.md").display()
            ))
        }
    }
}

fn parse_shard(spec: &str) -> railvib::Result<(usize, usize)> {
    let bad = || railvib::Error::InvalidInput {
        name: "shard",
        reason: format!("`{spec}` is not K/N with integers 1 <= K <= N"),
    };
    let (k, n) = spec.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

fn sweep(
    scenario: &Path,
    sets: &[String],
    out: &Path,
    parallel: bool,
    resume: bool,
    shard: Option<&str>,
) -> railvib::Result<String> {
    let base = Scenario::from_file(scenario)?;
    let shard = shard.map(parse_shard).transpose()?;
    // every case validated (fast) before anything is computed
    let sweep = Sweep::new(&base, sets)?;
    let (range, file) = match shard {
        Some((k, n)) => (sweep.shard(k, n)?, format!("sweep-{k}-of-{n}.csv")),
        None => (0..sweep.len(), "sweep.csv".to_string()),
    };
    let path = out.join(&file);
    let header = sweep.header();
    let identity = serde_json::json!({
        "scenario": base.resolved_json(),
        "sets": sets,
        "shard": shard.map(|(k, n)| format!("{k}/{n}")),
        "cases": [range.start, range.end],
        "version": env!("CARGO_PKG_VERSION"),
    })
    .to_string();
    let lock = OutputLock::acquire(out)?;
    let (mut table, resumed) = SweepFile::open(
        &path,
        &header,
        shard.is_none_or(|(k, _)| k == 1),
        range.clone(),
        &identity,
        resume,
    )?;
    let todo = range.start + resumed.kept..range.end;
    let b = bar(todo.len(), "cases");
    sweep.stream::<c64>(
        todo.clone(),
        parallel,
        &|d, _| b.set_position(d as u64),
        &mut |_, outcome| table.push_outcome(outcome),
    )?;
    b.finish_and_clear();
    let finished = table.finish()?;
    lock.release();
    if let Some(report) = finished.errors {
        return Err(railvib::Error::CasesFailed {
            failed: finished.failed,
            total: range.len(),
            report,
        });
    }
    Ok(format!(
        "{} cases{}{}; wrote {}",
        range.len(),
        shard.map_or(String::new(), |(k, n)| format!(
            " (part {k} of {n}: cases {}..{} of {})",
            range.start + 1,
            range.end,
            sweep.len()
        )),
        if resume && (resumed.kept > 0 || resumed.dropped > 0) {
            format!(
                ", {} of them from the interrupted run ({} rows kept, {} lines dropped as not verified and recomputed)",
                resumed.kept, resumed.kept, resumed.dropped
            )
        } else {
            String::new()
        },
        path.display()
    ))
}
