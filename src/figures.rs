//! The computations behind the paper's figures. The examples only write and draw what these
//! return, and the integration tests pin numbers from the same calls.

use crate::error::Result;
use crate::scalar::{to_f64, Field};
use crate::track::{Track, TrackParams};
use std::f64::consts::PI;

/// One row of Fig. 4: the moduli of the two right-going propagation constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropagationRow {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// Smaller modulus |μ1|.
    pub abs_mu1: f64,
    /// Larger modulus |μ2|.
    pub abs_mu2: f64,
}

/// Fig. 4: |μ1|, |μ2| of the *undamped* track (ν = 0 whatever `params.loss_angle` says) at
/// the frequencies `f_hz`.
///
/// # Errors
/// As [`Track::new`] and [`Track::propagation_moduli`].
pub fn fig4_propagation<A: Field>(
    params: &TrackParams,
    f_hz: &[f64],
) -> Result<Vec<PropagationRow>> {
    let track = Track::<A>::new(&params.with_loss_angle(0.0))?;
    f_hz.iter()
        .map(|&f| {
            let m = track.propagation_moduli(2.0 * PI * f)?;
            Ok(PropagationRow {
                f_hz: f,
                abs_mu1: m[0],
                abs_mu2: m[m.len().min(2) - 1],
            })
        })
        .collect()
}

/// One row of Fig. 5: the rail's point receptance at mid-span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceptanceRow {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// |u / F|, m/N.
    pub abs_receptance_m_per_n: f64,
    /// Phase of u / F, rad.
    pub phase_rad: f64,
}

/// Fig. 5: the rail displacement at the middle of a cell under a unit harmonic force at the
/// same point, with the track's own loss angle (0.2 in the paper).
///
/// # Errors
/// As [`Track::new`] and [`Track::point_receptance`].
pub fn fig5_receptance<A: Field>(params: &TrackParams, f_hz: &[f64]) -> Result<Vec<ReceptanceRow>> {
    let track = Track::<A>::new(params)?;
    let x = 0.5 * params.sleeper_spacing;
    f_hz.iter()
        .map(|&f| {
            let g = track.point_receptance(x, 2.0 * PI * f)?;
            Ok(ReceptanceRow {
                f_hz: f,
                abs_receptance_m_per_n: to_f64::<A>(g.abs()),
                phase_rad: to_f64::<A>(g.im()).atan2(to_f64::<A>(g.re())),
            })
        })
        .collect()
}

/// `f0, f0 + df, …` up to and including `f1` (within rounding).
pub fn uniform_hz(f0: f64, f1: f64, df: f64) -> Vec<f64> {
    let n = ((f1 - f0) / df + 1e-9).floor() as usize;
    (0..=n).map(|i| f0 + i as f64 * df).collect()
}

/// Draws a chart if the `plot` feature is on (no-op otherwise).
#[allow(unused_variables)]
pub(crate) fn chart(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    log: (bool, bool),
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    #[cfg(feature = "plot")]
    {
        use crate::plot::{line_chart, Chart, Series};
        let s: Vec<Series> = series
            .iter()
            .map(|(l, p)| Series {
                label: l,
                points: p,
            })
            .collect();
        line_chart(
            path,
            &Chart {
                title,
                x_label,
                y_label,
                log_x: log.0,
                log_y: log.1,
            },
            &s,
        )?;
    }
    Ok(())
}

/// Writes `fig4_propagation.csv` (`f_hz,abs_mu1,abs_mu2`) and `fig4_propagation.svg` into `dir`.
///
/// # Errors
/// [`crate::Error::Io`] when a file cannot be written.
pub fn write_fig4(dir: &std::path::Path, rows: &[PropagationRow]) -> Result<()> {
    crate::output::write_csv(
        &dir.join("fig4_propagation.csv"),
        &["f_hz", "abs_mu1", "abs_mu2"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_mu1, r.abs_mu2])
            .collect::<Vec<_>>(),
    )?;
    chart(
        &dir.join("fig4_propagation.svg"),
        "Fig. 4: wave propagation coefficients (undamped track)",
        "frequency (Hz)",
        "|mu|",
        (false, false),
        &[
            ("|mu1|", rows.iter().map(|r| (r.f_hz, r.abs_mu1)).collect()),
            ("|mu2|", rows.iter().map(|r| (r.f_hz, r.abs_mu2)).collect()),
        ],
    )
}

/// Writes `fig5_receptance.csv` (`f_hz,abs_receptance_m_per_n,phase_rad`) and
/// `fig5_receptance.svg` into `dir`.
///
/// # Errors
/// [`crate::Error::Io`] when a file cannot be written.
pub fn write_fig5(dir: &std::path::Path, rows: &[ReceptanceRow]) -> Result<()> {
    crate::output::write_csv(
        &dir.join("fig5_receptance.csv"),
        &["f_hz", "abs_receptance_m_per_n", "phase_rad"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_receptance_m_per_n, r.phase_rad])
            .collect::<Vec<_>>(),
    )?;
    chart(
        &dir.join("fig5_receptance.svg"),
        "Fig. 5: rail receptance at mid-span (nu = 0.2)",
        "frequency (Hz)",
        "|u/F| (m/N)",
        (false, false),
        &[(
            "mid-span point receptance",
            rows.iter()
                .map(|r| (r.f_hz, r.abs_receptance_m_per_n))
                .collect(),
        )],
    )
}
