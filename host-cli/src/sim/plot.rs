//! The detection and report curves of one or more simulations: the
//! cumulative fraction of trials detected (solid) and reported (dashed) by
//! each step, one colour per run (SVG, with `plotters`).

use std::path::Path;

use anyhow::{bail, Result};
use plotters::prelude::*;

/// Colours of the runs, first run first (then repeating).
const RUN_COLOURS: [RGBColor; 4] = [
    RGBColor(0x1F, 0x4E, 0xB4),
    RGBColor(0xB2, 0x18, 0x2B),
    RGBColor(0x1B, 0x78, 0x37),
    RGBColor(0x76, 0x2A, 0x83),
];

/// One run's curves: a label, and per step the fraction of trials detected
/// and reported by then.
pub struct Curves {
    /// Legend text.
    pub label: String,
    /// Fraction of trials detected by step `s`, `s = 0..`.
    pub detected: Vec<f64>,
    /// Fraction of trials reported by step `s`.
    pub reported: Vec<f64>,
}

/// Draws `runs` into an SVG document (returned as text); `title` on top.
pub fn curves_svg(title: &str, runs: &[Curves]) -> Result<String> {
    if runs.is_empty() {
        bail!("nothing to plot");
    }
    let steps = runs
        .iter()
        .map(|r| r.detected.len())
        .max()
        .unwrap_or(0)
        .max(2);
    let top = runs
        .iter()
        .flat_map(|r| r.detected.iter().chain(&r.reported))
        .copied()
        .fold(0.0f64, f64::max);
    let hi = ((top * 10.0).ceil() / 10.0 + 0.05).min(1.0);
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (1000, 640)).into_drawing_area();
        root.fill(&WHITE)?;
        root.draw(&Text::new(
            title.to_string(),
            (16, 10),
            ("sans-serif", 18).into_font().color(&BLACK),
        ))?;
        let (_, body) = root.split_vertically(40);
        let mut chart = ChartBuilder::on(&body)
            .margin(14)
            .margin_right(28)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..(steps - 1) as f64, 0f64..hi)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(0xEE, 0xEE, 0xEE))
            .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD))
            .x_desc("step")
            .y_desc("fraction of trials (cumulative)")
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.2}"))
            .draw()?;
        for (r, run) in runs.iter().enumerate() {
            let c = RUN_COLOURS[r % RUN_COLOURS.len()];
            let pts = |v: &[f64]| {
                v.iter()
                    .enumerate()
                    .map(|(s, &y)| (s as f64, y))
                    .collect::<Vec<_>>()
            };
            chart
                .draw_series(LineSeries::new(pts(&run.detected), c.stroke_width(2)))?
                .label(format!("{}: detected", run.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                });
            chart
                .draw_series(DashedLineSeries::new(
                    pts(&run.reported),
                    8,
                    5,
                    c.stroke_width(2),
                ))?
                .label(format!("{}: reported", run.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 10, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(0xAA, 0xAA, 0xAA))
            .label_font(("sans-serif", 13))
            .draw()?;
        root.present()?;
    }
    Ok(text)
}

/// Checks that `path` names an SVG file (the only format drawn).
pub fn check_svg_path(path: &Path) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(()),
        Some(other) => bail!(
            "{}: cannot write .{other} files, only SVG (.svg)",
            path.display()
        ),
        None => bail!("{}: give the output an .svg extension", path.display()),
    }
}
