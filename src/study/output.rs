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
        push_csv_line(&mut s, row);
    }
    s
}

/// Appends one CSV line (numbers as in [`csv_string`], then a newline) to `s`.
pub fn push_csv_line(s: &mut String, row: &[f64]) {
    for (j, v) in row.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        let _ = write!(s, "{v:?}");
    }
    s.push('\n');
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

/// The most vertices of one line of a picture.
pub const MAX_VERTICES: usize = 2000;

/// At most `max` points of a curve for drawing: the curve itself when it is short enough,
/// otherwise the first and last point and, of each of `max / 2 − 1` runs of consecutive points,
/// the lowest and the highest (in their order), so that peaks and troughs stay visible.
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let buckets = (max / 2).saturating_sub(1).max(1);
    if points.len() <= max || points.len() < 3 {
        return points.to_vec();
    }
    let inner = &points[1..points.len() - 1];
    let mut out = Vec::with_capacity(max);
    out.push(points[0]);
    for b in 0..buckets {
        let run = &inner[b * inner.len() / buckets..(b + 1) * inner.len() / buckets];
        let lo = run
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        let hi = run
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        if let (Some((i, &p)), Some((j, &q))) = (lo, hi) {
            match i.cmp(&j) {
                std::cmp::Ordering::Less => out.extend([p, q]),
                std::cmp::Ordering::Greater => out.extend([q, p]),
                std::cmp::Ordering::Equal => out.push(p),
            }
        }
    }
    out.push(points[points.len() - 1]);
    out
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
        let pts = decimate(&pts, MAX_VERTICES);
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
        let short: Vec<(&str, Vec<(f64, f64)>)> = series
            .iter()
            .map(|(l, p)| (*l, decimate(p, MAX_VERTICES)))
            .collect::<Vec<_>>();
        let s: Vec<Series> = short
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
