//! Sweeps over scenario keys: every combination of the values given for each key
//! (`section.name = a:b:step` or `v1,v2,…`), each case a full run, one row per case
//! (what `railvib sweep` writes to `sweep.csv`).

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

/// A validated sweep: the axes (key and values) and every case, built before anything is
/// computed.
#[derive(Debug, Clone)]
pub struct Sweep {
    axes: Vec<(String, Vec<f64>)>,
    cases: Vec<(Vec<f64>, Scenario)>,
}

/// One row per case: the axis values, the σ of [`SWEEP_SIGMAS`], Sperling's W_z and the
/// ISO 2631-1 Wk RMS of the car body.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// Column names.
    pub header: Vec<String>,
    /// One row per case, in the order of [`Sweep::cases`].
    pub rows: Vec<Vec<f64>>,
}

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
    /// [`Error::Scenario`] for a malformed `KEY=SPEC`, a key or value a case rejects, or more
    /// than [`MAX_CASES`] cases.
    pub fn new(base: &Scenario, sets: &[String]) -> Result<Self> {
        let mut axes: Vec<(String, Vec<f64>)> = Vec::new();
        for s in sets {
            let (k, v) = s.split_once('=').ok_or_else(|| {
                set_err(s, "expected KEY=SPEC, e.g. excitation.speed_kmh=80:250:10")
            })?;
            axes.push((k.trim().to_string(), parse_values(k.trim(), v)?));
        }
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
        let mut cases: Vec<(Vec<f64>, Scenario)> = vec![(vec![], base.clone())];
        for (k, vals) in &axes {
            let mut next = Vec::with_capacity(cases.len() * vals.len());
            for (vs, sc) in &cases {
                for &v in vals {
                    let mut vs2 = vs.clone();
                    vs2.push(v);
                    next.push((vs2, sc.with(k, v)?));
                }
            }
            cases = next;
        }
        Ok(Self { axes, cases })
    }

    /// The cases: axis values and scenario.
    pub fn cases(&self) -> &[(Vec<f64>, Scenario)] {
        &self.cases
    }

    /// Runs every case (in parallel over cases when `parallel`); `progress(done, total)` after
    /// each.
    ///
    /// # Errors
    /// The first failing case, in case order.
    pub fn run<A: Field>(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SweepResult> {
        let done = std::sync::atomic::AtomicUsize::new(0);
        let n = self.cases.len();
        let results = crate::coupled::sweep::map(&self.cases, parallel, |(_, sc)| {
            let r = sc.run::<A>(false, &|_, _| {});
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                n,
            );
            r
        });
        let mut header: Vec<String> = self.axes.iter().map(|(k, _)| k.clone()).collect();
        let names = super::run_responses();
        header.extend(SWEEP_SIGMAS.iter().map(|r| {
            let name = names.iter().find(|(q, _)| q == r).map_or("?", |(_, n)| n);
            super::run::sigma_key(name)
        }));
        header.push("sperling_wz".into());
        header.push("iso2631_wk_rms_m_s2".into());
        let mut rows = Vec::with_capacity(n);
        for ((vals, _), r) in self.cases.iter().zip(results) {
            let r: RunResult = r?;
            let mut row = vals.clone();
            for resp in SWEEP_SIGMAS {
                row.push(r.sigma(resp).unwrap_or(f64::NAN));
            }
            row.push(r.sperling_wz());
            row.push(r.iso2631_wk_rms());
            rows.push(row);
        }
        Ok(SweepResult { header, rows })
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
