//! Figures and tables of dnmm runs, as files a README can show: line plots of time series (or of
//! one quantity against another, like the platform's XY track) with one curve per engine, as SVG
//! (text is left to the viewer, so no font is needed where the figures are made), and Markdown
//! tables. Not here: running anything; the binary collects the series and calls this.

use plotters::prelude::*;
use std::fmt::Write as _;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Plotters refused to draw.
    #[error("drawing `{figure}`: {what}")]
    Draw {
        /// Figure title.
        figure: String,
        /// Plotters' message.
        what: String,
    },
    /// A figure has no finite point to draw.
    #[error("figure `{0}` has no finite point")]
    Empty(String),
}

/// One curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label (the engine).
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
}

/// One figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title, e.g. "Fig. 7: platform distance l".
    pub title: String,
    /// Label of the x axis, with its unit.
    pub x_label: String,
    /// Label of the y axis, with its unit.
    pub y_label: String,
    /// Curves, drawn in order.
    pub series: Vec<Series>,
    /// Draw x and y with the same scale (tracks in a plane).
    pub equal_axes: bool,
}

/// Colours by label: ideal blue, physical orange (as in the viewer), paths green; others after.
fn colour_of(label: &str, k: usize) -> RGBColor {
    const OTHERS: [RGBColor; 3] = [
        RGBColor(150, 60, 170),
        RGBColor(90, 90, 90),
        RGBColor(200, 40, 60),
    ];
    match label {
        "ideal" => RGBColor(50, 110, 220),
        "physical" => RGBColor(240, 120, 30),
        l if l.starts_with("path") => RGBColor(60, 190, 100),
        _ => OTHERS[k % OTHERS.len()],
    }
}

fn range_of(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi - lo > 0.0 {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-9)
    };
    Some((lo - pad, hi + pad))
}

/// The figure as an SVG document of `width` × `height` pixels.
///
/// # Errors
/// No finite point, or plotters failing.
pub fn render_svg(figure: &Figure, width: u32, height: u32) -> Result<String, ReportError> {
    let points = || figure.series.iter().flat_map(|s| s.points.iter());
    let (Some(mut xr), Some(mut yr)) = (
        range_of(points().map(|p| p.0)),
        range_of(points().map(|p| p.1)),
    ) else {
        return Err(ReportError::Empty(figure.title.clone()));
    };
    if figure.equal_axes {
        // Same metres per pixel on both axes (plot area about width − 90 by height − 80).
        let (w, h) = (f64::from(width) - 90.0, f64::from(height) - 80.0);
        let scale = ((xr.1 - xr.0) / w).max((yr.1 - yr.0) / h);
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (cx - 0.5 * scale * w, cx + 0.5 * scale * w);
        yr = (cy - 0.5 * scale * h, cy + 0.5 * scale * h);
    }
    let draw = |e: &dyn std::fmt::Display| ReportError::Draw {
        figure: figure.title.clone(),
        what: e.to_string(),
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&figure.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .x_desc(&figure.x_label)
            .y_desc(&figure.y_label)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| draw(&e))?;
        for (k, s) in figure.series.iter().enumerate() {
            let colour = colour_of(&s.label, k);
            // A desired path is drawn wide, under the tracks, so both stay visible.
            let width = if s.label.starts_with("path") { 6 } else { 2 };
            chart
                .draw_series(LineSeries::new(
                    s.points
                        .iter()
                        .copied()
                        .filter(|(x, y)| x.is_finite() && y.is_finite()),
                    colour.stroke_width(width),
                ))
                .map_err(|e| draw(&e))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(svg)
}

/// A Markdown table.
#[must_use]
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(
        out,
        "|{}|",
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out
}

/// RMS of the difference between two curves sampled at the same x values (the shorter length).
#[must_use]
pub fn rms_difference(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let sum: f64 = a.iter().zip(b).map(|(p, q)| (p.1 - q.1).powi(2)).sum();
    (sum / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_figure_renders_with_its_title_labels_and_curves() {
        let fig = Figure {
            title: "Fig. 7: l".into(),
            x_label: "t (s)".into(),
            y_label: "l (m)".into(),
            series: vec![
                Series {
                    label: "ideal".into(),
                    points: (0..50)
                        .map(|i| (f64::from(i), (-f64::from(i) / 10.0).exp()))
                        .collect(),
                },
                Series {
                    label: "physical".into(),
                    points: vec![(0.0, 1.0), (49.0, 0.1), (50.0, f64::NAN)],
                },
            ],
            equal_axes: false,
        };
        let svg = render_svg(&fig, 640, 400).unwrap();
        assert!(svg.starts_with("<svg"));
        for text in ["Fig. 7: l", "t (s)", "l (m)", "ideal", "physical"] {
            assert!(svg.contains(text), "{text}");
        }
        assert!(svg.matches("<polyline").count() >= 2);
    }

    #[test]
    fn an_empty_figure_is_an_error_and_rms_compares_curves() {
        let fig = Figure {
            title: "empty".into(),
            x_label: String::new(),
            y_label: String::new(),
            series: vec![],
            equal_axes: true,
        };
        assert!(render_svg(&fig, 100, 100).is_err());
        let a = [(0.0, 1.0), (1.0, 2.0)];
        let b = [(0.0, 1.0), (1.0, 4.0)];
        assert!((rms_difference(&a, &b) - 2.0_f64.sqrt()).abs() < 1e-12);
    }
}
