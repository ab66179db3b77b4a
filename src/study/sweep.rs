//! Sweeps over scenario keys: every combination of the values given for each key
//! (`section.name = a:b:step` or `v1,v2,…`), each case a run's σ and indices (its quadrature;
//! no PSDs on the output grid), one row per case (what `railvib sweep` writes to `sweep.csv`).
//! A key the rows do not depend on — `[simulation]`, `analysis.points`, `spacing`, `bands`,
//! `receptance_at` ([`super::keys`]) — is refused, in the file as in `--set`.
//!
//! Rows stream out in case order ([`Sweep::stream`]); a sweep splits into disjoint contiguous
//! parts ([`Sweep::shard`]) whose tables, concatenated in order, are the whole sweep's; and
//! [`SweepFile`] writes a table so that an interrupted sweep resumes where it stopped with the
//! same bytes as an uninterrupted one.

use super::{RunResult, Scenario};
use crate::coupled::Response;
use crate::error::{Error, Result};
use crate::scalar::Field;
use std::path::Path;

/// The most cases one sweep may have.
pub const MAX_CASES: usize = 100_000;

/// The responses whose σ are the columns of a sweep's table (named as in `summary.json`,
/// [`super::run::sigma_key`]).
pub const SWEEP_SIGMAS: [Response; 7] = [
    Response::Acceleration(0),
    Response::Acceleration(2),
    Response::Acceleration(4),
    Response::WheelForce(0),
    Response::WheelForce(1),
    Response::WheelForce(2),
    Response::WheelForce(3),
];

/// A validated sweep: the base scenario and the axes (key and values). Cases are made on
/// demand from their index (the last axis varies fastest), so memory does not grow with their
/// number; every case is validated when the sweep is built.
#[derive(Debug, Clone)]
pub struct Sweep {
    base: Scenario,
    axes: Vec<(String, Vec<f64>)>,
    len: usize,
}

/// One row per case: the axis values, the σ of [`SWEEP_SIGMAS`], Sperling's W_z and the
/// ISO 2631-1 Wk RMS of the car body.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// Column names.
    pub header: Vec<String>,
    /// One row per case, in case order.
    pub rows: Vec<Vec<f64>>,
}

/// Cases per batch of a streamed sweep: the rows of one batch are computed (in parallel) and
/// handed on, in order, before the next batch starts.
pub const BATCH: usize = 64;

fn set_err(key: &str, reason: &str) -> Error {
    Error::Scenario {
        file: "--set".into(),
        key: key.into(),
        reason: reason.into(),
        line: None,
    }
}

/// The values of one axis: `a:b:step` (inclusive, at most 1e5 values) or `v1,v2,…`.
///
/// # Errors
/// [`Error::Scenario`] naming the key for a malformed spec.
pub fn parse_values(key: &str, spec: &str) -> Result<Vec<f64>> {
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| set_err(key, &format!("`{s}` is not a number")))
    };
    if let Some((a, rest)) = spec.split_once(':') {
        let (b, step) = rest
            .split_once(':')
            .ok_or_else(|| set_err(key, "a range is a:b:step"))?;
        let (a, b, step) = (num(a)?, num(b)?, num(step)?);
        if !(step > 0.0 && b >= a) || (b - a) / step > 1e5 {
            return Err(set_err(
                key,
                "a range a:b:step needs b >= a, step > 0 and at most 1e5 values",
            ));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        Ok((0..=n).map(|i| a + i as f64 * step).collect())
    } else {
        spec.split(',').map(num).collect()
    }
}

impl Sweep {
    /// Every combination of `sets` (`KEY=SPEC` each) applied to `base`, each case validated.
    ///
    /// # Errors
    /// [`Error::Scenario`] for a malformed `KEY=SPEC`, a key given twice, both speed keys
    /// (`excitation.speed_kmh` and `excitation.speed_m_s`: one `--set` speed replaces the
    /// file's), a key or value a case rejects, a key of the file or of `--set` that the rows do
    /// not depend on ([`Scenario::refuse_unused`]: `[simulation]`, `analysis.points`, …), or
    /// more than [`MAX_CASES`] cases.
    pub fn new(base: &Scenario, sets: &[String]) -> Result<Self> {
        let mut axes: Vec<(String, Vec<f64>)> = Vec::new();
        for s in sets {
            Self::push_axis(&mut axes, s).map_err(|e| match e {
                Error::Scenario {
                    key, reason, line, ..
                } => Error::Scenario {
                    file: format!("--set {s}"),
                    key,
                    reason,
                    line,
                },
                other => other,
            })?;
        }
        Self::from_axes(base, axes, sets)
    }

    /// Parses the `--set` argument `s` onto `axes`.
    fn push_axis(axes: &mut Vec<(String, Vec<f64>)>, s: &str) -> Result<()> {
        {
            let (k, v) = s.split_once('=').ok_or_else(|| {
                set_err(s, "expected KEY=SPEC, e.g. excitation.speed_kmh=80:250:10")
            })?;
            let key = k.trim();
            if axes.iter().any(|(a, _)| a == key) {
                return Err(set_err(
                    key,
                    "given twice: give one --set per key (its values as a:b:step or v1,v2,…)",
                ));
            }
            const SPEEDS: [&str; 2] = ["excitation.speed_kmh", "excitation.speed_m_s"];
            if SPEEDS.contains(&key) {
                if let Some((other, _)) = axes.iter().find(|(a, _)| SPEEDS.contains(&a.as_str())) {
                    return Err(set_err(
                        key,
                        &format!("{other} is set too: the two keys say the same speed; sweep one of them (one --set replaces the scenario file's speed)"),
                    ));
                }
            }
            axes.push((key.to_string(), parse_values(key, v)?));
        }
        Ok(())
    }

    /// The sweep of `axes` on `base`, every case validated (`sets`: the arguments, for
    /// messages).
    fn from_axes(base: &Scenario, axes: Vec<(String, Vec<f64>)>, sets: &[String]) -> Result<Self> {
        let total = axes
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .unwrap_or(usize::MAX);
        if total > MAX_CASES {
            return Err(set_err(
                "-",
                &format!("{total} cases: a sweep takes at most {MAX_CASES}"),
            ));
        }
        let sweep = Self {
            base: base.clone(),
            axes,
            len: total,
        };
        for i in 0..total {
            sweep
                .case(i)
                // a key of the file or of --set that a sweep's rows do not depend on
                .and_then(|(_, case)| case.refuse_unused(super::Command::Sweep))
                .map_err(|e| sweep.blame(i, sets, e))?;
        }
        Ok(sweep)
    }

    /// The error `e` of case `index`, blamed on the `--set` argument of its key when the key
    /// is an axis (the base file otherwise), the case named in the reason: its index and
    /// axis values.
    fn blame(&self, index: usize, sets: &[String], e: Error) -> Error {
        let Error::Scenario {
            file,
            key,
            reason,
            line,
        } = e
        else {
            return e;
        };
        let mut rest = index;
        let mut values = vec![0.0; self.axes.len()];
        for (k, (_, vals)) in self.axes.iter().enumerate().rev() {
            values[k] = vals[rest % vals.len()];
            rest /= vals.len();
        }
        let at: Vec<String> = self
            .axes
            .iter()
            .zip(&values)
            .map(|((k, _), v)| format!("{k} = {}", crate::error::Num(*v)))
            .collect();
        let arg = self.axes.iter().position(|(a, _)| *a == key).and_then(|k| {
            sets.iter().find(|s| {
                s.split_once('=')
                    .is_some_and(|(a, _)| a.trim() == self.axes[k].0)
            })
        });
        match arg {
            Some(arg) => Error::Scenario {
                file: format!("--set {arg}"),
                key,
                reason: format!("case {index} ({}): {reason}", at.join(", ")),
                line: None,
            },
            None => Error::Scenario {
                file,
                key,
                reason: format!("case {index} ({}): {reason}", at.join(", ")),
                line,
            },
        }
    }

    /// The number of cases.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the sweep has no case (an axis without values).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Case `index` (0-based, last axis fastest): its axis values and its scenario.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `index` beyond the last case; [`Error::Scenario`] for a
    /// value the case rejects.
    pub fn case(&self, index: usize) -> Result<(Vec<f64>, Scenario)> {
        if index >= self.len {
            return Err(Error::InvalidInput {
                name: "index",
                reason: format!("case {index} of a sweep of {} cases", self.len),
            });
        }
        let mut rest = index;
        let mut values = vec![0.0; self.axes.len()];
        for (k, (_, vals)) in self.axes.iter().enumerate().rev() {
            values[k] = vals[rest % vals.len()];
            rest /= vals.len();
        }
        let edits: Vec<(&str, f64)> = self
            .axes
            .iter()
            .zip(&values)
            .map(|((key, _), &v)| (key.as_str(), v))
            .collect();
        let scenario = self.base.with_all(&edits)?;
        Ok((values, scenario))
    }

    /// The cases `[start, end)` of part `k` of `n` (1-based): contiguous, disjoint, in order,
    /// covering every case; part sizes differ by at most one.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `shard` unless `1 <= k <= n`.
    pub fn shard(&self, k: usize, n: usize) -> Result<std::ops::Range<usize>> {
        if !(n >= 1 && (1..=n).contains(&k)) {
            return Err(Error::InvalidInput {
                name: "shard",
                reason: format!("{k}/{n}: must be K/N with 1 <= K <= N"),
            });
        }
        let at = |j: usize| ((j as u128 * self.len as u128) / n as u128) as usize;
        Ok(at(k - 1)..at(k))
    }

    /// The column names of the sweep's table.
    pub fn header(&self) -> Vec<String> {
        let mut header: Vec<String> = self.axes.iter().map(|(k, _)| k.clone()).collect();
        let names = super::run_responses();
        header.extend(SWEEP_SIGMAS.iter().map(|r| {
            let name = names.iter().find(|(q, _)| q == r).map_or("?", |(_, n)| n);
            super::run::sigma_key(name)
        }));
        header.push("sperling_wz".into());
        header.push("iso2631_wk_rms_m_s2".into());
        header.push("sigma_max_relative_error".into());
        header
    }

    /// The row of case `index`: axis values, σ of [`SWEEP_SIGMAS`], W_z, ISO 2631-1 RMS, and
    /// the largest estimated relative error of the case's σ, bands and indices (at most its
    /// `sigma_tolerance` unless the quadrature ran out of its budget; see
    /// [`super::run::Integrals::converged`]).
    ///
    /// # Errors
    /// As [`Sweep::case`] and [`Scenario::run`].
    pub fn row<A: Field>(&self, index: usize) -> Result<Vec<f64>> {
        let (mut row, sc) = self.case(index)?;
        let r: RunResult = sc.run_sigmas::<A>()?;
        for resp in SWEEP_SIGMAS {
            row.push(r.sigma(resp).unwrap_or(f64::NAN));
        }
        row.push(r.sperling_wz());
        row.push(r.iso2631_wk_rms());
        row.push(r.integrals.max_relative_error);
        Ok(row)
    }

    /// Computes the rows of the cases in `range`, in batches of [`BATCH`] (in parallel within a
    /// batch when `parallel`), handing each row to `sink(index, row)` in case order as its
    /// batch finishes; `progress(done, total)` after each case. Memory does not grow with the
    /// number of cases.
    ///
    /// # Errors
    /// The first failing case (in case order), or the first error of `sink`; the rows before
    /// it have been handed on.
    pub fn stream<A: Field>(
        &self,
        range: std::ops::Range<usize>,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
        sink: &mut dyn FnMut(usize, Vec<f64>) -> Result<()>,
    ) -> Result<()> {
        let total = range.len();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let indices: Vec<usize> = range.collect();
        for batch in indices.chunks(BATCH) {
            let rows = crate::coupled::sweep::map(batch, parallel, |&i| {
                let r = self.row::<A>(i);
                progress(
                    done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                    total,
                );
                r
            });
            for (&i, row) in batch.iter().zip(rows) {
                sink(i, row?)?;
            }
        }
        Ok(())
    }

    /// Runs every case (in parallel over cases when `parallel`) and collects the table;
    /// `progress(done, total)` after each.
    ///
    /// # Errors
    /// The first failing case, in case order.
    pub fn run<A: Field>(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SweepResult> {
        let mut rows = Vec::new();
        self.stream::<A>(0..self.len, parallel, progress, &mut |_, r| {
            rows.push(r);
            Ok(())
        })?;
        Ok(SweepResult {
            header: self.header(),
            rows,
        })
    }
}

impl SweepResult {
    /// Writes the table as CSV to `path`, atomically (no partial file on failure).
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let h: Vec<&str> = self.header.iter().map(String::as_str).collect();
        super::output::write_csv(path, &h, &self.rows)
    }
}

/// A sweep table written row by row: to `PATH.partial` while rows come in, renamed to `PATH`
/// when the last row is written, with the sweep's identity in `PATH.resume` so that an
/// interrupted sweep can continue ([`SweepFile::open`] with `resume`). The finished file has the
/// same bytes whether or not the sweep was interrupted.
#[derive(Debug)]
pub struct SweepFile {
    path: std::path::PathBuf,
    partial: std::path::PathBuf,
    stamp: std::path::PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

fn with_suffix(path: &Path, suffix: &str) -> std::path::PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    std::path::PathBuf::from(s)
}

impl SweepFile {
    /// Opens the table `path` of a sweep identified by `identity` (any text that changes when
    /// the sweep's cases or columns do), with a header line when `header` is given. With
    /// `resume`, a partial table of the same identity is kept up to its last complete row, and
    /// the number of rows it holds is returned; otherwise (or when there is none) the table
    /// starts empty and 0 is returned.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `resume` when the partial table belongs to another sweep
    /// or its header differs; [`Error::Io`] when a file cannot be read or written.
    pub fn open(
        path: &Path,
        header: Option<&[String]>,
        identity: &str,
        resume: bool,
    ) -> Result<(Self, usize)> {
        use std::io::{Read, Seek, Write};
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() {
                std::fs::create_dir_all(dir)?;
            }
        }
        let partial = with_suffix(path, ".partial");
        let stamp = with_suffix(path, ".resume");
        let head = header.map(|h| format!("{}\n", h.join(",")));
        if resume && partial.exists() {
            let old = std::fs::read_to_string(&stamp).unwrap_or_default();
            if old != identity {
                return Err(Error::InvalidInput {
                    name: "resume",
                    reason: format!(
                        "{} belongs to another sweep (other scenario, --set or --shard); remove it or run without --resume",
                        partial.display()
                    ),
                });
            }
            let mut f = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(&partial)?;
            let mut text = String::new();
            f.read_to_string(&mut text)?;
            let body = match &head {
                Some(h) if text.starts_with(h.as_str()) => &text[h.len()..],
                Some(_) if text.is_empty() => "",
                Some(_) => {
                    return Err(Error::InvalidInput {
                        name: "resume",
                        reason: format!("{} has another header", partial.display()),
                    })
                }
                None => &text[..],
            };
            // keep complete rows only: cut after the last newline
            let keep_body = body.rfind('\n').map_or(0, |i| i + 1);
            let rows = body[..keep_body].matches('\n').count();
            let keep = (text.len() - body.len()) + keep_body;
            f.set_len(keep as u64)?;
            f.seek(std::io::SeekFrom::Start(keep as u64))?;
            let mut file = std::io::BufWriter::new(f);
            if keep == 0 {
                if let Some(h) = &head {
                    file.write_all(h.as_bytes())?;
                }
            }
            file.flush()?;
            return Ok((
                Self {
                    path: path.to_path_buf(),
                    partial,
                    stamp,
                    file,
                },
                rows,
            ));
        }
        std::fs::write(&stamp, identity)?;
        let mut file = std::io::BufWriter::new(std::fs::File::create(&partial)?);
        if let Some(h) = &head {
            file.write_all(h.as_bytes())?;
        }
        file.flush()?;
        Ok((
            Self {
                path: path.to_path_buf(),
                partial,
                stamp,
                file,
            },
            0,
        ))
    }

    /// Appends one row and flushes it to the file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be written.
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        use std::io::Write;
        let mut line = String::new();
        super::output::push_csv_line(&mut line, row);
        self.file.write_all(line.as_bytes())?;
        self.file.flush()?;
        Ok(())
    }

    /// Finishes the table: flushed, synced, renamed to its path; the identity file removed.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be synced or renamed.
    pub fn finish(self) -> Result<()> {
        let file = self
            .file
            .into_inner()
            .map_err(|e| Error::Io(e.into_error()))?;
        file.sync_all()?;
        std::fs::rename(&self.partial, &self.path)?;
        std::fs::remove_file(&self.stamp)?;
        Ok(())
    }
}
