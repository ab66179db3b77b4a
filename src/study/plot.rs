//! Line charts as SVG files (feature `plot`), drawn with plotters and an embedded DejaVu Sans
//! font (no system fonts needed), rendered in memory; the callers write them with the other
//! files of their command ([`crate::study::write_files`]).

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is embedded and valid; a failure would only lose the text, not the plot.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One curve of a chart.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points `(x, y)`.
    pub points: &'a [(f64, f64)],
}

/// Axes and title of a chart.
#[derive(Debug, Clone, Copy)]
pub struct Chart<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A plotters error as [`Error::Plot`] naming the chart.
fn plot_err<E: std::fmt::Debug>(chart: &str, e: E) -> Error {
    Error::Plot {
        chart: chart.to_string(),
        reason: format!("{e:?}"),
    }
}

fn fmt_tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

/// Draws the series into an SVG document in memory.
///
/// # Errors
/// [`Error::NoValues`] naming the chart and its series when no point can be drawn (every value
/// NaN, infinite, or not positive on a logarithmic axis: a numerical failure upstream);
/// [`Error::Plot`] when the plotting library fails.
pub fn render_svg(chart: &Chart, series: &[Series]) -> Result<String> {
    register_font();
    let ok = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!chart.log_x || x > 0.0) && (!chart.log_y || y > 0.0)
    };
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| s.points.iter().copied().filter(ok).collect())
        .collect();
    let all: Vec<(f64, f64)> = pts.iter().flatten().copied().collect();
    if all.is_empty() {
        let labels: Vec<&str> = series.iter().map(|s| s.label).collect();
        return Err(Error::NoValues {
            what: format!("{} ({})", chart.title, labels.join(", ")),
            reason: format!(
                "no value to draw: every value is NaN or infinite{} (the inputs are beyond what can be computed)",
                if chart.log_y || chart.log_x {
                    ", or not positive on a logarithmic axis"
                } else {
                    ""
                }
            ),
        });
    }
    let (mut x0, mut x1, mut y0, mut y1) = all.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if chart.log_y {
        y0 /= 1.5;
        y1 *= 1.5;
    } else {
        let pad = 0.05 * (y1 - y0).max(y1.abs() * 1e-3).max(1e-300);
        y0 -= pad;
        y1 += pad;
    }
    if chart.log_x {
        x0 = x0.max(1e-300);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(chart.title, e))?;
        macro_rules! draw {
            ($xr:expr, $yr:expr) => {{
                let mut c = ChartBuilder::on(&root)
                    .caption(chart.title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(45)
                    .y_label_area_size(80)
                    .build_cartesian_2d($xr, $yr)
                    .map_err(|e| plot_err(chart.title, e))?;
                c.configure_mesh()
                    .y_label_formatter(&|v: &f64| fmt_tick(*v))
                    .x_label_formatter(&|v: &f64| fmt_tick(*v))
                    .x_desc(chart.x_label)
                    .y_desc(chart.y_label)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| plot_err(chart.title, e))?;
                for (i, (s, p)) in series.iter().zip(&pts).enumerate() {
                    let col = COLORS[i % COLORS.len()];
                    c.draw_series(LineSeries::new(p.iter().copied(), col.stroke_width(2)))
                        .map_err(|e| plot_err(chart.title, e))?
                        .label(s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                }
                c.configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .draw()
                    .map_err(|e| plot_err(chart.title, e))?;
            }};
        }
        match (chart.log_x, chart.log_y) {
            (false, false) => draw!(x0..x1, y0..y1),
            (true, false) => draw!((x0..x1).log_scale(), y0..y1),
            (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
            (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
        }
        root.present().map_err(|e| plot_err(chart.title, e))?;
    }
    Ok(svg)
}
