//! Sweeps over scenario keys: every combination of the values given for each key
//! (`section.name = a:b:step` or `v1,v2,…`), each case a run's σ and indices (its quadrature;
//! no PSDs on the output grid), one row per case (what `railvib sweep` writes to `sweep.csv`).
//! A key the rows do not depend on — `[simulation]`, `analysis.points`, `spacing`, `bands`,
//! `receptance_at` ([`super::keys`]) — is refused, in the file as in `--set`.
//!
//! **Validation.** Every case is validated when the sweep is built, before anything is
//! computed, and the first refused is named: its index and axis values, the `--set` argument
//! of the key to blame (or the base file), the key, the value and the rule. [`Sweep::new`]
//! does it fast: the base is read once, each case's values are written into its fields (a
//! `[vehicle]` value into its field, each value read once by the section's own serde path)
//! and the rules that read them applied again, and the costly parts (the `[track]` section,
//! the budget's cost per solve, which builds the model, and count of quadrature nodes, the
//! lost-digit checks) are computed once per distinct combination of the axes they read (see
//! `FastCheck`); the first case it refuses is then validated in full, which gives the error.
//! [`Sweep::validate_full`] builds every case in full (0.3–0.6 ms each), the oracle: both give
//! the same verdict (`proptests/sweep_validation_props.rs`, on random sweeps and on vehicles
//! drawn at the budget's limit and at the lost-digit limit). The budget is first decided with
//! a count of quadrature nodes that holds for any vehicle
//! (`Scenario::quadrature_solves_bound`: no pole breaks, and two more panels for each of the
//! at most [`MAX_POLE_BREAKS`](crate::coupled::filon::MAX_POLE_BREAKS) any vehicle adds),
//! without the vehicle's eigenvalues; only a case that bound does not fit (a case near the
//! budget, or a vehicle with a field beyond 1e±50) gets its vehicle's own count, from its pole
//! breaks (the eigenvalues of its 20×20 state matrix). Both are counted per case without
//! building the panels ([`crate::coupled::filon::PanelEdges`]: the edges that do not depend on
//! the speed or the density — the band's, and for the exact count the vehicle's pole breaks —
//! made once per band or vehicle and band, the spectrum's jumps at the case's speed added; the
//! number the quadrature builds, `proptests/quadrature_count_props.rs`).
//!
//! Measured by `benches/sweep_validation.rs` (criterion, one core of a 2-core machine shared
//! with other builds, 2026-12-20, one run at a load average of about 5): a grid of 1e5 cases
//! over 80 models in 26–30 ms; 1e5 cases each with its own count of quadrature nodes (speed ×
//! band × density × vehicle) in 27–33 ms (1.43 s when each count built its panels); 1e5 cases
//! each with its own vehicle (`fast_1e5_cases_1e5_vehicles`) in 3.7–4.1 s (207 s, one
//! iteration at a load of about 11, about 30 s of CPU, when each vehicle was read by serde and
//! had its eigenvalues and its model's build). What remains per distinct value is what the
//! verdict needs of that value alone, which no other case shares: each distinct vehicle its
//! lost-digit scan, about 0.04 ms (81 % of that benchmark's samples are in
//! [`crate::coupled::digits::vehicle_condition`]: seven 10×10 complex LU solves); each
//! distinct band (`f_min_hz`, `f_max_hz`) its lost-digit scans, about 0.06 ms
//! (`fast_1e4_cases_1e3_bands`: 56–69 ms); each distinct track its model's build and
//! lost-digit scan, about 0.05 ms (`fast_1e4_cases_1e3_tracks`: 48–70 ms;
//! `fast_1e5_cases_1e4_tracks`: 0.43–0.65 s); each distinct wheel offset its model's build,
//! about 0.03 ms (`fast_1e4_cases_1e3_offsets`: 27–41 ms). A grid of 1e5 cases whose every
//! case has its own vehicle, band or track therefore takes about 4–6 s, its own offset about
//! 3 s.
//!
//! Rows stream out in case order ([`Sweep::stream`]); a sweep splits into disjoint contiguous
//! parts ([`Sweep::shard`]) whose tables, concatenated in order, are the whole sweep's; and
//! [`SweepFile`] writes a table so that an interrupted sweep resumes where it stopped with the
//! same bytes as an uninterrupted one.
//!
//! **A case that fails at run time** (validation passed, the computation did not: e.g. a
//! singular wave split) does not stop the sweep: [`Sweep::stream`] hands it on as a
//! [`CaseFailure`] and goes on. [`SweepFile`] keeps its row in the table with its axis values
//! and `NaN` in every other column, and lists it in `STEM-errors.csv` beside the table
//! (`sweep-errors.csv` beside `sweep.csv`, `sweep-2-of-3-errors.csv` beside
//! `sweep-2-of-3.csv`): columns `case` (the 0-based index of [`Sweep::case`]), the axis keys,
//! and `error` (the reason, in double quotes). A `NaN` row of the table is a failed case
//! exactly when it is listed there; with no failure the errors file is not written (and an old
//! one of the same name is removed).
//!
//! **The partial table** `PATH.partial` carries one more column than the table, `check`: per
//! row 16 hexadecimal digits of a 64-bit FNV-1a hash of the sweep's identity, the case index and
//! the row's text (and a failed case's reason, which follows the check in double quotes). On
//! resume ([`SweepFile::open`]) the rows are kept up to the first that does not verify (wrong
//! number of columns, a number not in the form the table writes, wrong check — which is also
//! what a row of another case gives — or beyond the table's cases); that row and everything
//! after it are dropped and recomputed. The finished table has no check column: its bytes are
//! an uninterrupted run's.

use super::output::file_err;
use super::{RunResult, Scenario};
use crate::coupled::Response;
use crate::error::{Error, Result};
use crate::scalar::Field;
use std::path::{Path, PathBuf};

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
    /// more than [`MAX_CASES`] cases. The first case refused is named (its index and axis
    /// values), with the error the case itself gives ([`Sweep::case`]).
    ///
    /// Every case is checked before anything is computed, fast (the [module docs](self)): the
    /// verdict is [`validate_full`](Self::validate_full)'s.
    pub fn new(base: &Scenario, sets: &[String]) -> Result<Self> {
        Self::build(base, sets, true)
    }

    /// [`Sweep::new`] with every case validated in full, one after the other: each built as
    /// [`Sweep::case`] builds it (its scenario's table edited and read again, the lost-digit
    /// check and the budget, which builds the model) — 0.3–0.6 ms a case. The oracle of the
    /// fast validation of [`Sweep::new`], whose verdict is the same.
    ///
    /// # Errors
    /// As [`Sweep::new`].
    pub fn validate_full(base: &Scenario, sets: &[String]) -> Result<Self> {
        Self::build(base, sets, false)
    }

    /// The sweep of `sets` on `base`, validated fast or in full.
    fn build(base: &Scenario, sets: &[String], fast: bool) -> Result<Self> {
        if let Some(vd) = &base.vehicle_data {
            return Err(Error::Scenario {
                file: base.source.clone(),
                key: vd.key().into(),
                reason: "railvib sweep does not take a vehicle given as data ([vehicle] layout other than \"paper\", [vehicle] file, [train]) yet: only railvib run does".into(),
                line: None,
            });
        }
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
        Self::from_axes(base, axes, sets, fast)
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

    /// The sweep of `axes` on `base`, every case validated, fast or in full (`sets`: the
    /// arguments, for messages).
    fn from_axes(
        base: &Scenario,
        axes: Vec<(String, Vec<f64>)>,
        sets: &[String],
        fast: bool,
    ) -> Result<Self> {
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
        let mut check = if fast { FastCheck::new(&sweep) } else { None };
        let lens: Vec<usize> = sweep.axes.iter().map(|(_, v)| v.len()).collect();
        let mut at = vec![0; lens.len()];
        for i in 0..total {
            if i > 0 {
                next_case(&mut at, &lens);
            }
            if check.as_mut().is_some_and(|c| c.passes(&at)) {
                continue;
            }
            // refused by the fast check (or no fast check): the case's own verdict and error
            sweep.validate_case(i, sets)?;
            debug_assert!(
                check.is_none(),
                "the fast validation refused case {i}, which the full validation accepts"
            );
        }
        Ok(sweep)
    }

    /// The full validation of case `index`: built as [`Sweep::case`] builds it, then the keys
    /// a sweep's rows do not depend on refused; the error blamed on its `--set` argument.
    fn validate_case(&self, index: usize, sets: &[String]) -> Result<()> {
        self.case(index)
            // a key of the file or of --set that a sweep's rows do not depend on
            .and_then(|(_, case)| case.refuse_unused(super::Command::Sweep))
            .map_err(|e| self.blame(index, sets, e))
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
    /// [`Error::Case`] naming the case (index and axis values) around the error of
    /// [`Sweep::case`] or [`Scenario::run`].
    pub fn row<A: Field>(&self, index: usize) -> Result<Vec<f64>> {
        let (values, sc) = self
            .case(index)
            .map_err(|e| self.case_error(index, None, e))?;
        self.compute::<A>(values.clone(), &sc)
            .map_err(|e| self.case_error(index, Some(&values), e))
    }

    /// The row of a case from its axis values and scenario.
    fn compute<A: Field>(&self, mut row: Vec<f64>, sc: &Scenario) -> Result<Vec<f64>> {
        let r: RunResult = sc.run_sigmas::<A>()?;
        for resp in SWEEP_SIGMAS {
            row.push(r.sigma(resp).unwrap_or(f64::NAN));
        }
        row.push(r.sperling_wz());
        row.push(r.iso2631_wk_rms());
        row.push(r.integrals.max_relative_error);
        Ok(row)
    }

    /// `error` of case `index` as [`Error::Case`], naming its axis values when known.
    fn case_error(&self, index: usize, values: Option<&[f64]>, error: Error) -> Error {
        let values = match values {
            Some(v) => self
                .axes
                .iter()
                .zip(v)
                .map(|((k, _), x)| format!("{k} = {x:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            None => "-".into(),
        };
        Error::Case {
            index,
            values,
            source: Box::new(error),
        }
    }

    /// One case's outcome: its row, or its axis values and the error that stopped it.
    fn outcome<A: Field>(&self, index: usize) -> std::result::Result<Vec<f64>, CaseFailure> {
        let (values, sc) = self.case(index).map_err(|error| CaseFailure {
            index,
            values: Vec::new(),
            error,
        })?;
        self.compute::<A>(values.clone(), &sc)
            .map_err(|error| CaseFailure {
                index,
                values,
                error,
            })
    }

    /// Computes the cases in `range`, in batches of [`BATCH`] (in parallel within a batch when
    /// `parallel`), handing each case's outcome to `sink(index, outcome)` in case order as its
    /// batch finishes: its row, or, for a case that fails at run time, a [`CaseFailure`] (its
    /// axis values and the error) — and the sweep goes on with the next case.
    /// `progress(done, total)` after each case. Memory does not grow with the number of cases.
    ///
    /// Returns the number of failed cases.
    ///
    /// # Errors
    /// Only the first error of `sink` (which stops the sweep; the outcomes before it have been
    /// handed on). A case's failure is not an error of `stream`.
    pub fn stream<A: Field>(
        &self,
        range: std::ops::Range<usize>,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
        sink: &mut dyn FnMut(usize, std::result::Result<Vec<f64>, CaseFailure>) -> Result<()>,
    ) -> Result<usize> {
        let total = range.len();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let indices: Vec<usize> = range.collect();
        let mut failed = 0;
        for batch in indices.chunks(BATCH) {
            let rows = crate::coupled::sweep::map(batch, parallel, |&i| {
                let r = self.outcome::<A>(i);
                progress(
                    done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                    total,
                );
                r
            });
            for (&i, row) in batch.iter().zip(rows) {
                failed += usize::from(row.is_err());
                sink(i, row)?;
            }
        }
        Ok(failed)
    }

    /// Runs every case (in parallel over cases when `parallel`) and collects the table;
    /// `progress(done, total)` after each.
    ///
    /// # Errors
    /// The first case that fails, in case order, as [`Error::Case`] naming it (the cases after
    /// it are not computed; [`Sweep::stream`] goes on past failures).
    pub fn run<A: Field>(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SweepResult> {
        let mut rows = Vec::new();
        self.stream::<A>(0..self.len, parallel, progress, &mut |i, r| match r {
            Ok(row) => {
                rows.push(row);
                Ok(())
            }
            Err(f) => Err(self.case_error(i, (!f.values.is_empty()).then_some(&f.values), f.error)),
        })?;
        Ok(SweepResult {
            header: self.header(),
            rows,
        })
    }
}

/// A case of a sweep that failed at run time ([`Sweep::stream`]).
#[derive(Debug)]
pub struct CaseFailure {
    /// The case's index (0-based, as [`Sweep::case`]).
    pub index: usize,
    /// Its axis values, in the order of the sweep's keys (empty if the case could not be made).
    pub values: Vec<f64>,
    /// Why it failed.
    pub error: Error,
}

impl SweepResult {
    /// Writes the table as CSV to `path`, atomically (no partial file on failure).
    ///
    /// # Errors
    /// [`Error::File`] naming `path` when the file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let h: Vec<&str> = self.header.iter().map(String::as_str).collect();
        super::output::write_csv(path, &h, &self.rows)
    }
}

/// What [`SweepFile::open`] kept of an interrupted table: the rows that verified, and the
/// lines (complete or not) dropped from the first that did not, to be recomputed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Resumed {
    /// Rows kept (the first cases of the table).
    pub kept: usize,
    /// Lines dropped (the first that did not verify and every line after it).
    pub dropped: usize,
}

/// What [`SweepFile::finish`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepFinished {
    /// Rows of the table (one per case).
    pub rows: usize,
    /// Cases that failed at run time (rows of `NaN` beyond their axis values).
    pub failed: usize,
    /// The errors file listing them, when any failed ([`SweepFile::errors_path`]).
    pub errors: Option<PathBuf>,
}

/// A sweep table written row by row: to `PATH.partial` while rows come in (each with its check,
/// see the [module docs](self)), and, when the last row is written, to `PATH` (and the failed
/// cases to [`SweepFile::errors_path`]), with the sweep's identity in `PATH.resume` so that an
/// interrupted sweep can continue ([`SweepFile::open`] with `resume`). The finished file has
/// the same bytes whether or not the sweep was interrupted.
#[derive(Debug)]
pub struct SweepFile {
    path: PathBuf,
    partial: PathBuf,
    stamp: PathBuf,
    errors: PathBuf,
    identity: String,
    header: Vec<String>,
    write_header: bool,
    cases: std::ops::Range<usize>,
    next: usize,
    file: std::io::BufWriter<std::fs::File>,
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// 64-bit FNV-1a of the parts, each followed by a 0xff separator (not a byte of UTF-8 text).
/// Written here because std's hashers are not stable across releases.
fn fnv1a64(parts: &[&[u8]]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    for part in parts {
        for &b in part.iter().chain(&[0xff]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(PRIME);
        }
    }
    h
}

/// The check of one row of a partial table.
fn row_check(identity: &str, index: usize, row: &str, reason: Option<&str>) -> u64 {
    let index = (index as u64).to_le_bytes();
    match reason {
        None => fnv1a64(&[identity.as_bytes(), &index, row.as_bytes()]),
        Some(r) => fnv1a64(&[
            identity.as_bytes(),
            &index,
            row.as_bytes(),
            b"!",
            r.as_bytes(),
        ]),
    }
}

/// The columns of a sweep's table after its axis values ([`Sweep::header`]).
const RESULT_COLUMNS: usize = SWEEP_SIGMAS.len() + 3;

impl SweepFile {
    /// The errors file of the table `path`: `STEM-errors.csv` beside it (`sweep-errors.csv` for
    /// `sweep.csv`).
    pub fn errors_path(path: &Path) -> PathBuf {
        let stem = path
            .file_stem()
            .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
        let name = match path.extension() {
            Some(e) => format!("{stem}-errors.{}", e.to_string_lossy()),
            None => format!("{stem}-errors"),
        };
        path.with_file_name(name)
    }

    /// Opens the table `path` of the cases `cases` of a sweep identified by `identity` (any text
    /// that changes when the sweep's cases or columns do), with the columns `header` (written
    /// as the first line when `write_header`). With `resume`, a partial table of the same
    /// identity is kept up to the first row that does not verify (see the [module docs](self));
    /// the rest is dropped and the numbers of rows kept and lines dropped returned. Otherwise
    /// (or when there is none) the table starts empty.
    ///
    /// The table and its errors file are checked first ([`super::check_outputs`]).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `resume` when the partial table belongs to another sweep;
    /// [`Error::File`] naming the path that cannot be read or written.
    pub fn open(
        path: &Path,
        header: &[String],
        write_header: bool,
        cases: std::ops::Range<usize>,
        identity: &str,
        resume: bool,
    ) -> Result<(Self, Resumed)> {
        let errors = Self::errors_path(path);
        let dir = path.parent().unwrap_or(Path::new(""));
        let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
        let names: Vec<String> = [name(path), name(&errors)].into_iter().flatten().collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        super::check_outputs(dir, &names)?;
        let partial = with_suffix(path, ".partial");
        let stamp = with_suffix(path, ".resume");
        let file = if resume {
            // kept as it is until its rows are verified
            std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .read(true)
                .write(true)
                .open(&partial)
                .map_err(file_err(&partial, "open"))?
        } else {
            super::write_atomic(&stamp, identity.as_bytes())?;
            std::fs::File::create(&partial).map_err(file_err(&partial, "create"))?
        };
        let mut table = Self {
            path: path.to_path_buf(),
            partial,
            stamp,
            errors,
            identity: identity.to_string(),
            header: header.to_vec(),
            write_header,
            next: cases.start,
            cases,
            file: std::io::BufWriter::new(file),
        };
        let (resumed, empty) = if resume {
            table.resume_partial()?
        } else {
            (Resumed::default(), true)
        };
        if empty && table.write_header {
            let head = table.partial_header();
            table.write_line(&head)?;
        }
        Ok((table, resumed))
    }

    /// The header line of the partial table (with its check column).
    fn partial_header(&self) -> String {
        format!("{},check\n", self.header.join(","))
    }

    /// Keeps the rows of the partial table that verify and truncates the rest; true when the
    /// file is left empty.
    fn resume_partial(&mut self) -> Result<(Resumed, bool)> {
        use std::io::{Read, Seek};
        let old = std::fs::read_to_string(&self.stamp).unwrap_or_default();
        let f = self.file.get_mut();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes)
            .map_err(file_err(&self.partial, "read"))?;
        if bytes.is_empty() {
            // nothing to resume from (no partial table, or an empty one): a fresh start
            super::write_atomic(&self.stamp, self.identity.as_bytes())?;
            return Ok((Resumed::default(), true));
        }
        if old != self.identity {
            return Err(Error::InvalidInput {
                name: "resume",
                reason: format!(
                    "{} belongs to another sweep (other scenario, --set or --shard); remove it or run without --resume",
                    self.partial.display()
                ),
            });
        }
        let head = self.partial_header();
        let start = if !self.write_header {
            Some(0)
        } else if bytes.starts_with(head.as_bytes()) {
            Some(head.len())
        } else {
            None
        };
        let (keep, kept, dropped) = match start {
            Some(start) => self.verified_prefix(&bytes, start),
            // another header: nothing of it is trusted
            None => (0, 0, bytes.split_inclusive(|&b| b == b'\n').count()),
        };
        let f = self.file.get_mut();
        f.set_len(keep as u64)
            .and_then(|()| f.seek(std::io::SeekFrom::End(0)))
            .map_err(file_err(&self.partial, "truncate"))?;
        self.next = self.cases.start + kept;
        Ok((Resumed { kept, dropped }, keep == 0))
    }

    /// `(bytes to keep, rows kept, lines dropped)` of the partial table `bytes` whose rows start
    /// at `start`.
    fn verified_prefix(&self, bytes: &[u8], start: usize) -> (usize, usize, usize) {
        let mut keep = start;
        let mut kept = 0;
        let mut lines = bytes[start..].split_inclusive(|&b| b == b'\n');
        while let Some(line) = lines.next() {
            let ok = kept < self.cases.len()
                && line.strip_suffix(b"\n").is_some_and(|l| {
                    std::str::from_utf8(l)
                        .ok()
                        .and_then(|l| self.verify(l, self.cases.start + kept))
                        .is_some()
                });
            if !ok {
                return (keep, kept, 1 + lines.count());
            }
            keep += line.len();
            kept += 1;
        }
        (keep, kept, 0)
    }

    /// The row's text and a failed case's reason when `line` (without its newline) is a row of
    /// case `index` of this table that verifies.
    fn verify<'a>(&self, line: &'a str, index: usize) -> Option<(&'a str, Option<&'a str>)> {
        let (body, reason) = match line.find('"') {
            Some(q) => {
                let r = line[q + 1..].strip_suffix('"')?;
                if r.contains('"') {
                    return None;
                }
                (line[..q].strip_suffix(',')?, Some(r))
            }
            None => (line, None),
        };
        let (row, check) = body.rsplit_once(',')?;
        let hex = |b: u8| b.is_ascii_digit() || (b'a'..=b'f').contains(&b);
        if check.len() != 16 || !check.bytes().all(hex) {
            return None;
        }
        let check = u64::from_str_radix(check, 16).ok()?;
        let mut n = 0;
        for field in row.split(',') {
            let v: f64 = field.parse().ok()?;
            if format!("{v:?}") != field {
                return None;
            }
            n += 1;
        }
        (n == self.header.len() && check == row_check(&self.identity, index, row, reason))
            .then_some((row, reason))
    }

    fn write_line(&mut self, line: &str) -> Result<()> {
        use std::io::Write;
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(file_err(&self.partial, "write"))
    }

    fn push_line(&mut self, row: &[f64], reason: Option<&str>) -> Result<()> {
        if self.next >= self.cases.end {
            return Err(Error::InvalidInput {
                name: "row",
                reason: format!(
                    "{}: every one of its {} cases is written; a row beyond them",
                    self.path.display(),
                    self.cases.len()
                ),
            });
        }
        if row.len() != self.header.len() {
            return Err(Error::InvalidInput {
                name: "row",
                reason: format!(
                    "{} values for a table of {} columns",
                    row.len(),
                    self.header.len()
                ),
            });
        }
        let mut text = String::new();
        super::output::push_csv_line(&mut text, row);
        text.pop();
        let check = row_check(&self.identity, self.next, &text, reason);
        let line = match reason {
            None => format!("{text},{check:016x}\n"),
            Some(r) => format!("{text},{check:016x},\"{r}\"\n"),
        };
        self.write_line(&line)?;
        self.next += 1;
        Ok(())
    }

    /// Appends the row of the next case and flushes it to the file.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `row` when it has not the header's length or every case
    /// of the table is written; [`Error::File`] when it cannot be written.
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        self.push_line(row, None)
    }

    /// Appends the next case as failed at run time: its axis `values`, `NaN` in every other
    /// column, and `reason` (double quotes and line breaks in it become single quotes and
    /// spaces), listed in the errors file when the table is finished.
    ///
    /// # Errors
    /// As [`push`](Self::push).
    pub fn push_failure(&mut self, values: &[f64], reason: &str) -> Result<()> {
        let mut row = values.to_vec();
        row.resize(self.header.len().max(values.len()), f64::NAN);
        let reason = reason.replace('"', "'").replace(['\n', '\r'], " ");
        self.push_line(&row, Some(&reason))
    }

    /// Appends one outcome of [`Sweep::stream`]: [`push`](Self::push) for a row,
    /// [`push_failure`](Self::push_failure) for a failed case.
    ///
    /// # Errors
    /// As [`push`](Self::push).
    pub fn push_outcome(
        &mut self,
        outcome: std::result::Result<Vec<f64>, CaseFailure>,
    ) -> Result<()> {
        match outcome {
            Ok(row) => self.push(&row),
            Err(f) => self.push_failure(&f.values, &f.error.to_string()),
        }
    }

    /// Finishes the table once every case is written: the partial table synced, read back
    /// (every row verified again), and the table (without the check column) and, when a case
    /// failed, the errors file written together ([`super::write_files`]'s staging: both or
    /// neither); then the partial table and the identity file are removed (and an old errors
    /// file when none failed).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `rows` when not every case is written or the partial
    /// table changed meanwhile; [`Error::File`] naming the path that cannot be read, written or
    /// removed.
    pub fn finish(mut self) -> Result<SweepFinished> {
        use std::io::{BufRead, Write};
        self.file
            .flush()
            .map_err(file_err(&self.partial, "write"))?;
        self.file
            .get_ref()
            .sync_all()
            .map_err(file_err(&self.partial, "sync"))?;
        let rows = self.next - self.cases.start;
        if self.next != self.cases.end {
            return Err(Error::InvalidInput {
                name: "rows",
                reason: format!(
                    "{}: {rows} of its {} rows written; finish it after the last",
                    self.partial.display(),
                    self.cases.len()
                ),
            });
        }
        let changed = |line: usize| Error::InvalidInput {
            name: "rows",
            reason: format!(
                "{}: line {line} changed while the sweep ran; run the sweep again",
                self.partial.display()
            ),
        };
        let axes = self.header.len().saturating_sub(RESULT_COLUMNS);
        let reader = std::io::BufReader::new(
            std::fs::File::open(&self.partial).map_err(file_err(&self.partial, "read"))?,
        );
        let mut table = super::Staged::new(&self.path)?;
        let mut errors: Option<super::Staged> = None;
        let mut lines = reader.lines();
        if self.write_header {
            let head = lines
                .next()
                .transpose()
                .map_err(file_err(&self.partial, "read"))?;
            if head.as_deref().map(|h| format!("{h}\n")) != Some(self.partial_header()) {
                return Err(changed(1));
            }
            table.write(format!("{}\n", self.header.join(",")).as_bytes())?;
        }
        let mut failed = 0;
        let mut count = 0;
        for (k, line) in lines.enumerate() {
            let line = line.map_err(file_err(&self.partial, "read"))?;
            let index = self.cases.start + k;
            let at = k + 1 + usize::from(self.write_header);
            let (row, reason) = self
                .verify(&line, index)
                .filter(|_| k < self.cases.len())
                .ok_or_else(|| changed(at))?;
            table.write(format!("{row}\n").as_bytes())?;
            count += 1;
            if let Some(reason) = reason {
                failed += 1;
                if errors.is_none() {
                    let mut e = super::Staged::new(&self.errors)?;
                    let keys = self.header[..axes].join(",");
                    let sep = if axes > 0 { "," } else { "" };
                    e.write(format!("case{sep}{keys},error\n").as_bytes())?;
                    errors = Some(e);
                }
                let values: Vec<&str> = row.split(',').take(axes).collect();
                let sep = if axes > 0 { "," } else { "" };
                if let Some(e) = errors.as_mut() {
                    e.write(format!("{index}{sep}{},\"{reason}\"\n", values.join(",")).as_bytes())?;
                }
            }
        }
        if count != rows {
            return Err(changed(count + 1 + usize::from(self.write_header)));
        }
        let mut staged = vec![table];
        staged.extend(errors);
        super::Staged::persist_all(staged)?;
        if failed == 0 {
            match std::fs::remove_file(&self.errors) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(file_err(&self.errors, "remove the old errors file")(e))
                }
                _ => {}
            }
        }
        std::fs::remove_file(&self.partial).map_err(file_err(&self.partial, "remove"))?;
        std::fs::remove_file(&self.stamp).map_err(file_err(&self.stamp, "remove"))?;
        Ok(SweepFinished {
            rows,
            failed,
            errors: (failed > 0).then_some(self.errors),
        })
    }
}

/// The axis indices of the case after `at` (last axis fastest).
fn next_case(at: &mut [usize], lens: &[usize]) {
    for k in (0..at.len()).rev() {
        at[k] += 1;
        if at[k] < lens[k] {
            return;
        }
        at[k] = 0;
    }
}

/// What an axis's key writes in a case's scenario: the fast validation's classes of input.
/// Every cached verdict of [`FastCheck`] is keyed by the axes of the classes its function reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Writes {
    /// A key of `[vehicle]`: the vehicle.
    Vehicle,
    /// A key of `[track]` but `first_wheel_offset` and `pattern`: the track (and its pattern).
    Track,
    /// `track.first_wheel_offset`.
    Offset,
    /// `excitation.speed_kmh` or `excitation.speed_m_s`.
    Speed,
    /// `analysis.f_min_hz` or `analysis.f_max_hz`.
    Band,
    /// `analysis.points`.
    Points,
    /// `analysis.fem_margin` (and the FEM model's margin).
    Margin,
    /// `analysis.grid_density`.
    Density,
    /// `analysis.sigma_tolerance`.
    Tolerance,
}

impl Writes {
    /// The class of `key` (`section.name`), or `None` for a key the fast validation leaves to
    /// the full one (a key that takes no number, an unknown section, `track.pattern`, …).
    fn of(key: &str) -> Option<Self> {
        let (section, name) = key.split_once('.')?;
        if name.contains('.') {
            return None;
        }
        Some(match (section, name) {
            ("vehicle", _) => Writes::Vehicle,
            ("track", "first_wheel_offset") => Writes::Offset,
            ("track", "pattern") => return None,
            ("track", _) => Writes::Track,
            ("excitation", "speed_kmh" | "speed_m_s") => Writes::Speed,
            ("analysis", "f_min_hz" | "f_max_hz") => Writes::Band,
            ("analysis", "points") => Writes::Points,
            ("analysis", "fem_margin") => Writes::Margin,
            ("analysis", "grid_density") => Writes::Density,
            ("analysis", "sigma_tolerance") => Writes::Tolerance,
            _ => return None,
        })
    }

    /// True for the classes whose value is a field of the scenario read from the table as a
    /// number (not a section read by serde).
    fn is_scalar(self) -> bool {
        !matches!(self, Writes::Vehicle | Writes::Track)
    }
}

/// One axis as the fast validation sees it.
#[derive(Debug)]
struct FastAxis {
    /// The key's name in its section.
    name: String,
    /// What it writes.
    writes: Writes,
    /// Each value as the case's table takes it ([`Scenario::edit_value`]); `None` for a
    /// value the edit itself refuses (not a whole number for an integer key).
    values: Vec<Option<toml::Value>>,
    /// For a `[vehicle]` axis, each value as the section reads it ([`vehicle_fields`]),
    /// `None` for one it refuses; empty for other axes.
    field: Vec<Option<f64>>,
}

/// The values of the `[vehicle]` axis `axis` as the full path's section reads them: each
/// written alone into the base's table and read by the same serde path
/// ([`read_section`](super::scenario::read_section)), `None` for a value it refuses (as it
/// refuses every table holding it: each key is read alone first). `None` in all when a read
/// differs from the base's vehicle (`base`) in more than the axis's field: then the fields
/// cannot be written one by one ([`vehicle_of`]) and the sweep is validated in full.
fn vehicle_fields(
    base: &crate::vehicle::VehicleParams,
    table: &toml::Table,
    axis: &FastAxis,
) -> Option<Vec<Option<f64>>> {
    use crate::vehicle::VehicleParams;
    let one = |v: &toml::Value| -> Option<Option<f64>> {
        let mut t = table.clone();
        t.insert(axis.name.clone(), v.clone());
        let Ok(mut read) = super::scenario::read_section::<VehicleParams>(&t, &[]) else {
            return Some(None);
        };
        let x = *read.field_mut(&axis.name)?;
        let mut set = *base;
        *set.field_mut(&axis.name)? = x;
        (set == read).then_some(Some(x))
    };
    axis.values
        .iter()
        .map(|v| v.as_ref().map_or(Some(None), one))
        .collect()
}

/// The case's vehicle: the base's (`base`, read by the full path's serde) with each
/// `[vehicle]` axis's value at `at` written into its field, as the section reads a table whose
/// every key is one field ([`vehicle_fields`]); `None` when a value is refused.
fn vehicle_of(
    axes: &[FastAxis],
    base: &crate::vehicle::VehicleParams,
    at: &[usize],
) -> Option<crate::vehicle::VehicleParams> {
    let mut p = *base;
    for (a, &i) in axes.iter().zip(at) {
        if a.writes == Writes::Vehicle {
            *p.field_mut(&a.name)? = a.field[i]?;
        }
    }
    Some(p)
}

/// Verdicts cached by the values of some axes: one slot per combination of their indices (a
/// mixed-radix index over those axes alone), so at most as many slots as cases.
///
/// A slot is right for every case whose indices on those axes are the slot's exactly when the
/// cached function reads nothing that another axis writes: each cache below says why its axes
/// are all the function reads (the base is fixed for the whole sweep).
#[derive(Debug)]
struct Cache<T> {
    /// `(axis, stride)` of the axes the slot depends on.
    axes: Vec<(usize, usize)>,
    slots: Vec<Option<T>>,
}

impl<T> Cache<T> {
    /// A cache keyed by the axes that write one of `reads`.
    fn new(axes: &[FastAxis], reads: &[Writes]) -> Self {
        let (keyed, slots) = keyed_axes(axes, reads);
        Self {
            axes: keyed,
            slots: (0..slots).map(|_| None).collect(),
        }
    }

    /// The verdict of the case at the axis indices `at`, made by `make` the first time.
    fn get(&mut self, at: &[usize], make: impl FnOnce() -> T) -> &T {
        let slot = slot_of(&self.axes, at);
        self.slots[slot].get_or_insert_with(make)
    }
}

/// `(axis, stride)` of the axes that write one of `reads` (a mixed-radix index over them, the
/// last axis fastest), and the number of their combinations.
fn keyed_axes(axes: &[FastAxis], reads: &[Writes]) -> (Vec<(usize, usize)>, usize) {
    let mut keyed = Vec::new();
    let mut stride = 1;
    for (k, a) in axes.iter().enumerate().rev() {
        if reads.contains(&a.writes) {
            keyed.push((k, stride));
            stride *= a.values.len();
        }
    }
    (keyed, stride)
}

/// The slot of the axis indices `at` among the combinations of the `keyed` axes.
fn slot_of(keyed: &[(usize, usize)], at: &[usize]) -> usize {
    keyed.iter().map(|&(k, stride)| at[k] * stride).sum()
}

/// The most values a [`BoundedCache`] holds.
const BOUNDED_SLOTS: usize = 4096;

/// A [`Cache`] for values too large to keep one per combination of its axes (a
/// [`PanelEdges`](crate::coupled::filon::PanelEdges) is a few kB): it holds at most
/// [`BOUNDED_SLOTS`], and when full is emptied and filled again. A grid with more distinct
/// combinations of its axes than that makes a value again each time a case leaves them, so a
/// grid whose every case has its own combination makes one per case (what the value costs; no
/// more).
#[derive(Debug)]
struct BoundedCache<T> {
    /// `(axis, stride)` of the axes the value depends on.
    axes: Vec<(usize, usize)>,
    held: std::collections::HashMap<usize, T>,
}

impl<T> BoundedCache<T> {
    /// A bounded cache keyed by the axes that write one of `reads`.
    fn new(axes: &[FastAxis], reads: &[Writes]) -> Self {
        Self {
            axes: keyed_axes(axes, reads).0,
            held: std::collections::HashMap::new(),
        }
    }

    /// The value of the case at the axis indices `at`, made by `make` when not held.
    fn get(&mut self, at: &[usize], make: impl FnOnce() -> T) -> &T {
        let slot = slot_of(&self.axes, at);
        if self.held.len() >= BOUNDED_SLOTS && !self.held.contains_key(&slot) {
            self.held.clear();
        }
        self.held.entry(slot).or_insert_with(make)
    }
}

/// The section `table` with the values at `at` of the `axes` writing `class`.
fn section_of(axes: &[FastAxis], table: &toml::Table, class: Writes, at: &[usize]) -> toml::Table {
    let mut t = table.clone();
    for (a, &i) in axes.iter().zip(at) {
        if a.writes == class {
            if let Some(v) = &a.values[i] {
                t.insert(a.name.clone(), v.clone());
            }
        }
    }
    t
}

/// A case's vehicle: `[vehicle]` read and validated, and its pole breaks, computed only when
/// the budget needs them (`None` when the budget's [`crate::vehicle::Vehicle::new`] or
/// eigenvalues refuse it).
#[derive(Debug, Clone)]
struct VehicleEntry {
    params: crate::vehicle::VehicleParams,
    /// [`super::budget::state_matrix_finite`]: the pole breaks cannot fail but by LAPACK's
    /// iteration not converging.
    finite: bool,
    poles: std::cell::OnceCell<Option<Vec<f64>>>,
}

/// A case's track: `[track]` read and validated, its pattern (the base's) built on it.
#[derive(Debug, Clone, Copy)]
struct TrackEntry {
    params: crate::track::TrackParams,
    /// The pattern's length, m, when there is a pattern.
    pattern_length: Option<f64>,
}

/// The fast validation of a sweep: whether each case passes the full validation
/// ([`Sweep::validate_full`]), without building it.
///
/// A case of the full path is the base's table ([`Scenario::to_table`]) with the axis values
/// written in ([`Scenario::edit_value`]) and read again ([`Scenario::from_toml_str`]'s
/// rules, the budget, the lost-digit check), then the keys a sweep does not read refused. Here
/// the base is read once (`work`, the base as a case with no edit gives it), each case's values
/// are written into its fields, and every rule that reads a field an axis writes is applied
/// again with the same functions: the sections `[vehicle]` and `[track]` are read by the same
/// serde path from the base's section with the case's values; the per-value rules
/// ([`super::scenario::rules`]) run per case (each a comparison or two); the refusal of unread
/// keys is the same for every case (it reads which keys are given and fields no number can
/// set), so it is decided once; and the costly parts — the sections, the pole breaks, the
/// budget's cost per solve (which builds the model) and count of quadrature nodes (counted,
/// not built: [`Scenario::quadrature_solves_counted`]), the lost-digit checks — are cached by
/// the axes they read ([`Cache`], [`BoundedCache`]).
///
/// Only pass or fail is decided here: the first case refused is then validated in full, which
/// gives its error, so the message is the full path's by construction.
struct FastCheck {
    /// The base as a case with no edit reads it; each case's values are written over it.
    work: Scenario,
    /// The base's `[vehicle]` as the full path reads it.
    vehicle: crate::vehicle::VehicleParams,
    /// The base's `[track]` table, every key explicit.
    track_table: toml::Table,
    axes: Vec<FastAxis>,
    /// The pattern's length on the current case's track, m (with a pattern).
    pattern_length: Option<f64>,
    /// Set when every case is refused (a key the sweep does not read).
    all_refused: bool,
    /// Keyed by the `[vehicle]` axes: the section is read from the base's table and those
    /// axes' values alone, and the pole breaks are a function of the vehicle alone.
    vehicles: Cache<Option<VehicleEntry>>,
    /// Keyed by the `[track]` axes (but `first_wheel_offset`): the section is read from the
    /// base's table and those values, the pattern is the base's built on that track.
    tracks: Cache<Option<TrackEntry>>,
    /// µs per solve, keyed by the track, offset and margin axes, and the vehicle's when one
    /// writes `half_bogie_spacing` or `half_wheelbase`: [`Scenario::solve_cost`] reads
    /// `pattern` (the base's), `track`, `first_wheel_offset`, `analysis.model` (the base's
    /// kind, its margin an axis's) and, of a vehicle that passed `validate` (every case that
    /// reaches the budget), its wheel distances alone (the model's wheel positions; the rest
    /// of the vehicle no rule of [`crate::coupled::CoupledModel::new`] reads).
    costs: Cache<Option<f64>>,
    /// An upper bound on the nodes of the quadrature's initial panels whatever the vehicle
    /// ([`Scenario::quadrature_solves_bound`]), keyed by the band, speed and density axes:
    /// when the budget holds with it (for a vehicle whose pole breaks cannot fail), the
    /// exact count, and the vehicle's eigenvalues, are not needed.
    bounds: Cache<Option<usize>>,
    /// The panels' edges with no pole breaks, keyed by the band axes.
    bare_edges: BoundedCache<Option<crate::coupled::filon::PanelEdges>>,
    /// Nodes of the quadrature's initial panels, keyed by the vehicle, band, speed and density
    /// axes: [`Scenario::quadrature_solves`] reads the pole breaks (the vehicle's), the speed,
    /// `f_min_hz`, `f_max_hz`, `grid_density`, and the base's `bands` and spectrum. Counted
    /// from `edges` and `wavenumbers` ([`Scenario::quadrature_solves_counted`], the same
    /// number), without building the panels.
    quadrature: Cache<Option<usize>>,
    /// The panels' edges but the spectrum's jumps, keyed by the vehicle and band axes:
    /// [`Scenario::quadrature_edges`] reads the pole breaks (the vehicle's), `f_min_hz`,
    /// `f_max_hz` and the base's `bands`.
    edges: BoundedCache<Option<crate::coupled::filon::PanelEdges>>,
    /// The base spectrum's wavenumber breakpoints, rad/m, ascending.
    wavenumbers: Vec<f64>,
    /// The vehicle's lost-digit verdict, keyed by the vehicle and band axes: it reads
    /// `vehicle`, `f_min_hz`, `f_max_hz` alone.
    vehicle_digits: Cache<bool>,
    /// The track's lost-digit verdict, keyed by the track and band axes: it reads `track`,
    /// the base's pattern and model kind, `f_min_hz`, `f_max_hz` alone.
    track_digits: Cache<bool>,
}

impl FastCheck {
    /// The fast check of `sweep`, or `None` when a case must be validated in full (the base
    /// itself is refused as a case with no edit, or an axis's key is of no class of
    /// [`Writes`]: such keys take no number, so the first case is refused at once).
    fn new(sweep: &Sweep) -> Option<Self> {
        let base = &sweep.base;
        let work = base.with_all(&[]).ok()?;
        let table = base.to_table();
        let section = |name: &str| table.get(name).and_then(|v| v.as_table()).cloned();
        // the given keys are the same in every case, and what refuse_unused reads besides
        // them (model, rail model, damping, mode, pattern) no number can set
        let mut given = work.clone();
        for (key, _) in &sweep.axes {
            if !given.given.0.iter().any(|g| g == key) {
                given.given.0.push(key.clone());
            }
        }
        let all_refused = given.refuse_unused(super::Command::Sweep).is_err();
        let mut axes = Vec::new();
        for (key, values) in &sweep.axes {
            let writes = Writes::of(key)?;
            let (sec, name) = key.split_once('.')?;
            let t = section(sec)?;
            let values: Vec<Option<toml::Value>> = values
                .iter()
                .map(|&v| base.edit_value(key, &t, name, v).ok())
                .collect();
            // a number field takes a float, `analysis.points` an integer (as the table holds)
            let fits = |v: &toml::Value| match writes {
                Writes::Points => v.is_integer(),
                w if w.is_scalar() => v.is_float(),
                _ => true,
            };
            if !values.iter().flatten().all(fits) {
                return None;
            }
            axes.push(FastAxis {
                name: name.to_string(),
                writes,
                values,
                field: Vec::new(),
            });
        }
        let vehicle_table = section("vehicle")?;
        for a in axes.iter_mut().filter(|a| a.writes == Writes::Vehicle) {
            a.field = vehicle_fields(&work.vehicle, &vehicle_table, a)?;
        }
        use Writes::*;
        // the cost per solve reads the vehicle's wheel distances alone
        let geometry = axes.iter().any(|a| {
            a.writes == Vehicle
                && matches!(a.name.as_str(), "half_bogie_spacing" | "half_wheelbase")
        });
        let cost_reads: &[Writes] = if geometry {
            &[Vehicle, Track, Offset, Margin]
        } else {
            &[Track, Offset, Margin]
        };
        let mut wavenumbers = work.spectrum.as_dyn().breakpoints();
        wavenumbers.sort_by(f64::total_cmp);
        Some(Self {
            wavenumbers,
            vehicle: work.vehicle,
            work,
            track_table: section("track")?,
            all_refused,
            pattern_length: None,
            vehicles: Cache::new(&axes, &[Vehicle]),
            tracks: Cache::new(&axes, &[Track]),
            costs: Cache::new(&axes, cost_reads),
            bounds: Cache::new(&axes, &[Band, Speed, Density]),
            bare_edges: BoundedCache::new(&axes, &[Band]),
            quadrature: Cache::new(&axes, &[Vehicle, Band, Speed, Density]),
            edges: BoundedCache::new(&axes, &[Vehicle, Band]),
            vehicle_digits: Cache::new(&axes, &[Vehicle, Band]),
            track_digits: Cache::new(&axes, &[Track, Band]),
            axes,
        })
    }

    /// True when the case at the axis indices `at` passes the full validation.
    fn passes(&mut self, at: &[usize]) -> bool {
        if self.all_refused {
            return false;
        }
        // the edits themselves (a whole number for an integer key)
        if self
            .axes
            .iter()
            .zip(at)
            .any(|(a, &i)| a.values[i].is_none())
        {
            return false;
        }
        self.sections(at) && self.fields(at) && self.budget(at) && self.digits(at)
    }

    /// `[vehicle]` and `[track]` as the full path reads them, written into `work`.
    fn sections(&mut self, at: &[usize]) -> bool {
        use crate::study::scenario::read_section;
        let (axes, base) = (&self.axes, &self.vehicle);
        let vehicle = self.vehicles.get(at, || {
            let params = vehicle_of(axes, base, at)?;
            params.validate().ok()?;
            Some(VehicleEntry {
                params,
                finite: super::budget::state_matrix_finite(&params),
                poles: std::cell::OnceCell::new(),
            })
        });
        let Some(v) = vehicle else { return false };
        self.work.vehicle = v.params;
        let (axes, track_table, pattern) = (&self.axes, &self.track_table, &self.work.pattern);
        let track = self.tracks.get(at, || {
            let tt = section_of(axes, track_table, Writes::Track, at);
            let params: crate::track::TrackParams =
                read_section(&tt, &["first_wheel_offset", "pattern"]).ok()?;
            params.validate().ok()?;
            let pattern_length = match pattern {
                Some(spec) => Some(spec.build(&params).ok()?.length()),
                None => None,
            };
            Some(TrackEntry {
                params,
                pattern_length,
            })
        });
        let Some(t) = *track else { return false };
        self.work.track = t.params;
        self.pattern_length = t.pattern_length;
        true
    }

    /// The axes' numbers written into `work`'s fields, and the rules of
    /// [`super::scenario::rules`] that read them (all of them, as the full path applies them).
    fn fields(&mut self, at: &[usize]) -> bool {
        use super::scenario::rules;
        let w = &mut self.work;
        // the speed as written (km/h or m/s) for the rule's message; the base's in m/s
        let mut speed_given = w.speed;
        for (a, &i) in self.axes.iter().zip(at) {
            let Some(v) = &a.values[i] else { return false };
            let x = v.as_float().unwrap_or(f64::NAN);
            match (a.writes, a.name.as_str()) {
                (Writes::Offset, _) => w.first_wheel_offset = x,
                (Writes::Speed, "speed_kmh") => {
                    speed_given = x;
                    w.speed = x / 3.6;
                }
                (Writes::Speed, _) => {
                    speed_given = x;
                    w.speed = x;
                }
                (Writes::Band, "f_min_hz") => w.analysis.f_min_hz = x,
                (Writes::Band, _) => w.analysis.f_max_hz = x,
                (Writes::Points, _) => match v.as_integer().map(rules::points) {
                    Some(Ok(p)) => w.analysis.points = p,
                    _ => return false,
                },
                (Writes::Margin, _) => {
                    w.analysis.fem_margin = x;
                    if let crate::coupled::TrackModel::Fem { margin } = &mut w.analysis.model {
                        *margin = x;
                    }
                }
                (Writes::Density, _) => w.analysis.grid_density = x,
                (Writes::Tolerance, _) => w.analysis.sigma_tolerance = x,
                (Writes::Vehicle | Writes::Track, _) => {}
            }
        }
        let a = &w.analysis;
        let l = self.pattern_length.unwrap_or(w.track.sleeper_spacing);
        rules::offset(w.first_wheel_offset, l).is_ok()
            && rules::speed(speed_given, w.speed).is_ok()
            && rules::f_min(a.f_min_hz).is_ok()
            && rules::f_max(a.f_max_hz, a.f_min_hz).is_ok()
            && rules::fem_margin(a.fem_margin).is_ok()
            && rules::grid_density(a.grid_density).is_ok()
            && rules::sigma_tolerance(a.sigma_tolerance).is_ok()
            && a.bands
                .iter()
                .all(|&(lo, hi)| rules::band(&[lo, hi], a.f_min_hz, a.f_max_hz).is_ok())
            && rules::receptance_at(
                &a.receptance_at,
                w.track.sleeper_spacing,
                self.pattern_length,
            )
            .is_ok()
            && w.simulation.check(a.f_max_hz).is_ok()
            && rules::pattern_model(w.pattern.is_some(), a.model).is_ok()
    }

    /// [`Scenario::check_budget`] from the cached cost per solve and count of quadrature
    /// nodes: first with the bound that holds for any vehicle ([`FastCheck::bound`]), which
    /// decides a case within the budget without the vehicle's eigenvalues; the vehicle's
    /// exact count only when the bound cannot (near the budget, or a vehicle whose pole
    /// breaks might fail).
    fn budget(&mut self, at: &[usize]) -> bool {
        use super::budget::{pole_breaks, refinement_solves, run_seconds, WORK_BUDGET_S};
        let work = &self.work;
        let Some(us) = *self
            .costs
            .get(at, || work.solve_cost().ok().map(|c| c.us_per_solve))
        else {
            return false;
        };
        let points = self.work.analysis.points;
        // run_seconds grows with the count: within the budget at the bound, within at the count
        let fits = |q: usize| run_seconds(points, q, refinement_solves(q), us) <= WORK_BUDGET_S;
        let bound = self.bound(at);
        let (work, wavenumbers, edges) = (&self.work, &self.wavenumbers, &mut self.edges);
        let Some(v) = self.vehicles.get(at, || None) else {
            return false;
        };
        if v.finite && bound.is_some_and(fits) {
            return true;
        }
        let Some(poles) = v.poles.get_or_init(|| pole_breaks(&v.params).ok()) else {
            return false;
        };
        let quadrature = *self.quadrature.get(at, || {
            let edges = edges.get(at, || work.quadrature_edges(poles).ok());
            work.quadrature_solves_counted(edges.as_ref()?, wavenumbers)
                .ok()
        });
        quadrature.is_some_and(fits)
    }

    /// [`Scenario::quadrature_solves_bound`] of the case at `at` (`None` when the count
    /// itself is refused: then so is the exact one, which is left to decide).
    fn bound(&mut self, at: &[usize]) -> Option<usize> {
        let (work, wavenumbers, bare) = (&self.work, &self.wavenumbers, &mut self.bare_edges);
        *self.bounds.get(at, || {
            let edges = bare.get(at, || work.quadrature_edges(&[]).ok());
            work.quadrature_solves_bound(edges.as_ref()?, wavenumbers)
                .ok()
        })
    }

    /// [`Scenario::refuse_lost_digits`] (for c64, as a case is read) from its cached parts.
    fn digits(&mut self, at: &[usize]) -> bool {
        use crate::scalar::c64;
        let work = &self.work;
        *self
            .vehicle_digits
            .get(at, || work.vehicle_lost_digits::<c64>().is_ok())
            && *self
                .track_digits
                .get(at, || work.track_lost_digits::<c64>().is_ok())
    }
}
