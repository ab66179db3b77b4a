//! Output files: CSV tables written atomically (a temporary file renamed into place), so that a
//! failed run never leaves a partial file behind.

use crate::error::Result;
use std::fmt::Write as _;
use std::path::Path;

/// Writes `bytes` to `path` atomically: to `path.tmp` first, then renamed. Creates the parent
/// folder if needed.
///
/// # Errors
/// [`crate::Error::Io`] when the folder cannot be made or the file cannot be written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Formats a CSV table: a header line and one line per row, numbers in Rust's shortest
/// round-trip form (exponent notation for very small or large values).
pub fn csv_string(header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for row in rows {
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v:?}");
        }
        s.push('\n');
    }
    s
}

/// Formats a CSV table given by columns: `x` first, then each of `cols` (all of `x`'s length).
///
/// # Panics
/// If a column is shorter than `x`.
pub fn csv_columns(header: &[&str], x: &[f64], cols: &[Vec<f64>]) -> String {
    let rows: Vec<Vec<f64>> = (0..x.len())
        .map(|i| {
            std::iter::once(x[i])
                .chain(cols.iter().map(|c| c[i]))
                .collect()
        })
        .collect();
    csv_string(header, &rows)
}

/// Writes a CSV table atomically (see [`write_atomic`], [`csv_string`]).
///
/// # Errors
/// As [`write_atomic`].
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    write_atomic(path, csv_string(header, rows).as_bytes())
}

/// Renders one PSD (per Hz, log–log) as an SVG document, or `None` without the `plot` feature.
///
/// # Errors
/// [`crate::Error::Io`] when drawing fails.
#[allow(unused_variables)]
pub fn render_psd_chart(title: &str, psd: &crate::stats::Psd) -> Result<Option<String>> {
    #[cfg(feature = "plot")]
    {
        let pts: Vec<(f64, f64)> = psd.f_hz().into_iter().zip(psd.per_hz()).collect();
        let unit = psd.psd_unit(crate::stats::PsdBasis::PerHz);
        let y = format!("PSD ({unit})");
        return crate::study::plot::render_svg(
            &crate::study::plot::Chart {
                title,
                x_label: "frequency (Hz)",
                y_label: &y,
                log_x: true,
                log_y: true,
            },
            &[crate::study::plot::Series {
                label: &psd.name,
                points: &pts,
            }],
        )
        .map(Some);
    }
    #[allow(unreachable_code)]
    Ok(None)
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
        use crate::study::plot::{line_chart, Chart, Series};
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
