//! Pictures of plans and experiments, drawn with `plotters` into SVG:
//!
//! - [`render_map`]: the POC heat map with the agents' paths, exchanges,
//!   the mobile entity's route and the static entity (`nartplan render`);
//! - [`plot_series`]: per-agent VoM, CSI and EAK over the mission, with the
//!   exchanges marked (`nartplan plot`);
//! - [`experiment_chart`]: each metric per use case as bars with error bars
//!   (`nartplan experiment --plot`).
//!
//! The elements the tests count have fixed styles, documented on the
//! constants below: in a map, each agent's path is one `<polyline>` in its
//! [`agent_colour`] with stroke width [`PATH_WIDTH`], and each exchange one
//! `<circle>` filled with [`EXCHANGE_COLOUR`] of radius [`EXCHANGE_RADIUS`]
//! (the legend's sample is one pixel larger);
//! in a series plot, each exchange step is one vertical `<polyline>` per
//! panel in [`EXCHANGE_COLOUR`].

use std::path::Path;

use anyhow::{bail, Result};
use nartplan_core::{AgentKind, Cell, Mission};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::output::{is_stdout, write_output};
use crate::trace::Trace;

/// Stroke width of an agent's path in a map, pixels.
pub const PATH_WIDTH: u32 = 3;
/// Stroke width of an agent's line in a series plot, pixels.
pub const SERIES_WIDTH: u32 = 2;
/// Fill of an exchange marker (map) and colour of an exchange line (series plot).
pub const EXCHANGE_COLOUR: RGBColor = RGBColor(0x00, 0xB7, 0xEB);
/// Radius of an exchange marker in a map, pixels.
pub const EXCHANGE_RADIUS: u32 = 5;
/// Colour of the mobile entity and its route.
pub const MOBILE_COLOUR: RGBColor = RGBColor(0x8A, 0x8A, 0x8A);
/// Colour of the static entity.
pub const STATIC_COLOUR: RGBColor = RGBColor(0x00, 0x00, 0x00);
/// Fill of an invalid cell.
pub const INVALID_COLOUR: RGBColor = RGBColor(0x70, 0x70, 0x70);

/// Colours of the UAVs, UAV 0 first (then repeating).
const UAV_COLOURS: [RGBColor; 8] = [
    RGBColor(0x1F, 0x4E, 0xB4),
    RGBColor(0x1B, 0x78, 0x37),
    RGBColor(0x76, 0x2A, 0x83),
    RGBColor(0xB2, 0x18, 0x2B),
    RGBColor(0x00, 0x6D, 0x77),
    RGBColor(0x8C, 0x51, 0x0A),
    RGBColor(0xC5, 0x1B, 0x7D),
    RGBColor(0x35, 0x35, 0x35),
];

/// Colours of the bars of an experiment chart, one per row (then repeating).
const BAR_COLOURS: [RGBColor; 10] = [
    RGBColor(0x4E, 0x79, 0xA7),
    RGBColor(0xF2, 0x8E, 0x2B),
    RGBColor(0xE1, 0x57, 0x59),
    RGBColor(0x76, 0xB7, 0xB2),
    RGBColor(0x59, 0xA1, 0x4F),
    RGBColor(0xED, 0xC9, 0x48),
    RGBColor(0xB0, 0x7A, 0xA1),
    RGBColor(0xFF, 0x9D, 0xA7),
    RGBColor(0x9C, 0x75, 0x5F),
    RGBColor(0xBA, 0xB0, 0xAC),
];

/// Colour of agent `i` (mission order) of kind `kind`; `uav` counts UAVs only.
pub fn agent_colour(kind: AgentKind, uav: usize) -> RGBColor {
    match kind {
        AgentKind::Uav => UAV_COLOURS[uav % UAV_COLOURS.len()],
        AgentKind::StaticEntity => STATIC_COLOUR,
        AgentKind::MobileEntity => MOBILE_COLOUR,
    }
}

/// The heat map's colour for `t` in `[0, 1]`: light yellow to orange.
fn heat(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 3] = [
        (0.0, [255.0, 255.0, 229.0]),
        (0.5, [254.0, 217.0, 142.0]),
        (1.0, [246.0, 166.0, 96.0]),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = if t <= STOPS[1].0 { 0 } else { 1 };
    let (t0, c0) = STOPS[k];
    let (t1, c1) = STOPS[k + 1];
    let u = (t - t0) / (t1 - t0);
    let ch = |j: usize| (c0[j] + (c1[j] - c0[j]) * u).round() as u8;
    RGBColor(ch(0), ch(1), ch(2))
}

/// Writes an SVG document drawn by `draw` (given the root area) to `path`
/// (`-`: standard output) with [`write_output`], never over one of `inputs`.
fn write_svg(
    path: &Path,
    inputs: &[&Path],
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        _ if is_stdout(path) => {}
        Some("svg") => {}
        Some(other) => bail!(
            "{}: cannot write .{other} files, only SVG (.svg)",
            path.display()
        ),
        None => bail!("{}: give the output an .svg extension", path.display()),
    }
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    write_output(path, text.as_bytes(), inputs)
}

/// A "nice" length for a scale bar: 1, 2 or 5 times a power of ten, at most `max`.
fn nice_length(max: f64) -> f64 {
    if max <= 0.0 {
        return 0.0;
    }
    let p = 10f64.powf(max.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&l| l <= max)
        .unwrap_or(p)
}

/// `1.5 km` or `500 m`.
fn metres_label(m: f64) -> String {
    if m >= 1000.0 {
        format!("{} km", m / 1000.0)
    } else {
        format!("{m} m")
    }
}

/// What [`render_map`] draws: the mission, the plan's trace and the title's text.
pub struct MapScene<'a> {
    /// The mission.
    pub mission: &'a Mission,
    /// The plan's trace.
    pub trace: &'a Trace,
    /// The title's first line (e.g. the files and the use case).
    pub title: String,
    /// How the map's axes are labelled.
    pub axes: MapAxes,
}

/// Axis labels of [`render_map`]: descriptions and the length of one tick unit.
#[derive(Clone, Debug, PartialEq)]
pub struct MapAxes {
    /// Description of the x axis.
    pub x_desc: String,
    /// Description of the y axis.
    pub y_desc: String,
    /// Metres per axis unit (1: metres; `cell_m`: cells).
    pub unit_m: f64,
}

impl Default for MapAxes {
    fn default() -> Self {
        MapAxes {
            x_desc: "east of the grid corner (m)".into(),
            y_desc: "north of the grid corner (m)".into(),
            unit_m: 1.0,
        }
    }
}

/// Centre of cell `c`, metres east and north of the grid corner.
fn centre_m(m: &Mission, c: Cell) -> (f64, f64) {
    let (x, y) = m.grid().xy(c);
    let s = m.grid().cell_m() as f64;
    ((x as f64 + 0.5) * s, (y as f64 + 0.5) * s)
}

/// Renders a plan on its mission's POC map into an SVG file at `path`
/// (`-`: standard output), never over one of `inputs`.
pub fn render_map(path: &Path, inputs: &[&Path], scene: &MapScene) -> Result<()> {
    let m = scene.mission;
    let tr = scene.trace;
    let grid = m.grid();
    let (w, h) = (grid.width() as u32, grid.height() as u32);
    let cell_m = grid.cell_m() as f64;
    let (wm, hm) = (w as f64 * cell_m, h as f64 * cell_m);
    let ppc = (720 / w.max(h)).clamp(6, 60);
    let (map_w, map_h) = (w * ppc, h * ppc);
    let (margin, ylab, xlab) = (12u32, 70u32, 50u32);
    let left_w = margin + ylab + map_w + margin;
    let left_h = margin + map_h + xlab + margin;
    let (bar_w, legend_w, title_h) = (110u32, 300u32, 64u32);
    let size = (left_w + bar_w + legend_w, title_h + left_h.max(560));

    let poc = m.poc_map();
    let max_poc = (0..grid.len())
        .filter(|&c| grid.is_valid(c as Cell))
        .map(|c| poc[c] as f64)
        .fold(0.0f64, f64::max);
    let scale_top = if max_poc > 0.0 { max_poc } else { 1.0 };

    write_svg(path, inputs, size, |root| {
        // Title: files and use case, then the main metrics.
        let x = &tr.metrics;
        let title_style = ("sans-serif", 22).into_font().color(&BLACK);
        root.draw(&Text::new(scene.title.clone(), (16, 10), title_style))?;
        let sub = format!(
            "J = {:.4}  ·  TPOC = {:.2} %  ·  ETR = {}  ·  EART = {:.2} steps",
            x.j, x.tpoc, x.etr, x.eart
        );
        root.draw(&Text::new(
            sub,
            (16, 38),
            ("sans-serif", 17).into_font().color(&BLACK),
        ))?;
        let (_, body) = root.split_vertically(title_h);
        let (left, rest) = body.split_horizontally(left_w);
        // Exactly the map's height, so that cells stay square.
        let (left, _) = left.split_vertically(left_h);
        let (bar_area, legend_area) = rest.split_horizontally(bar_w);

        let mut chart = ChartBuilder::on(&left)
            .margin(margin)
            .x_label_area_size(xlab)
            .y_label_area_size(ylab)
            .build_cartesian_2d(0f64..wm, 0f64..hm)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(scene.axes.x_desc.as_str())
            .y_desc(scene.axes.y_desc.as_str())
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_label_formatter(&|v| format!("{:.0}", v / scene.axes.unit_m))
            .y_label_formatter(&|v| format!("{:.0}", v / scene.axes.unit_m))
            .draw()?;

        // Heat map and invalid cells.
        let cell_rect = |c: usize| {
            let (cx, cy) = grid.xy(c as Cell);
            let (x0, y0) = (cx as f64 * cell_m, cy as f64 * cell_m);
            [(x0, y0), (x0 + cell_m, y0 + cell_m)]
        };
        chart.draw_series((0..grid.len()).map(|c| {
            let fill = if grid.is_valid(c as Cell) {
                heat(poc[c] as f64 / scale_top)
            } else {
                INVALID_COLOUR
            };
            Rectangle::new(cell_rect(c), fill.filled())
        }))?;
        // Faint cell borders.
        chart.draw_series((0..grid.len()).map(|c| {
            Rectangle::new(
                cell_rect(c),
                ShapeStyle {
                    color: RGBColor(0xC8, 0xC8, 0xC8).to_rgba(),
                    filled: false,
                    stroke_width: 1,
                },
            )
        }))?;
        // Invalid cells: a cross over the grey.
        let cross = RGBColor(0xB0, 0xB0, 0xB0).stroke_width(1);
        for c in (0..grid.len()).filter(|&c| !grid.is_valid(c as Cell)) {
            let [(x0, y0), (x1, y1)] = cell_rect(c);
            chart.draw_series([
                PathElement::new(vec![(x0, y0), (x1, y1)], cross),
                PathElement::new(vec![(x0, y1), (x1, y0)], cross),
            ])?;
        }

        // The mobile entity's circuit (dashed, closed).
        let route = m.route();
        if !route.is_empty() {
            let mut pts: Vec<(f64, f64)> = route.iter().map(|&c| centre_m(m, c)).collect();
            pts.push(pts[0]);
            let style = MOBILE_COLOUR.stroke_width(2);
            chart.draw_series(DashedLineSeries::new(pts, 8, 6, style))?;
        }

        // Paths: each agent offset a little so that shared cells stay readable.
        let uav_count = tr.kinds.iter().filter(|k| **k == AgentKind::Uav).count();
        let mut uav = 0usize;
        for (i, kind) in tr.kinds.iter().enumerate() {
            let colour = agent_colour(*kind, uav);
            let cells = tr.path(i);
            match kind {
                AgentKind::StaticEntity => {
                    if let Some(&c) = cells.first() {
                        let p = centre_m(m, c);
                        let r = (ppc as f64 * 0.45).max(7.0);
                        let star: Vec<(i32, i32)> = (0..10)
                            .map(|k| {
                                let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
                                let rr = if k % 2 == 0 { r } else { r * 0.45 };
                                ((rr * a.cos()).round() as i32, (rr * a.sin()).round() as i32)
                            })
                            .collect();
                        chart.draw_series(std::iter::once(
                            EmptyElement::at(p)
                                + Polygon::new(star, STATIC_COLOUR.filled())
                                + Text::new(
                                    tr.names[i].clone(),
                                    (r as i32 + 2, -6),
                                    ("sans-serif", 13).into_font().color(&BLACK),
                                ),
                        ))?;
                    }
                    continue;
                }
                AgentKind::MobileEntity => {
                    // Where it starts and which way it goes round.
                    if let Some(&c) = cells.first() {
                        let p = centre_m(m, c);
                        chart.draw_series(std::iter::once(
                            EmptyElement::at(p)
                                + Circle::new((0, 0), 6, MOBILE_COLOUR.filled())
                                + Text::new(
                                    format!("{} start", tr.names[i]),
                                    (8, 4),
                                    ("sans-serif", 13).into_font().color(&BLACK),
                                ),
                        ))?;
                    }
                    let circuit: Vec<Cell> = route.to_vec();
                    draw_arrows(&mut chart, m, &circuit, 0.0, MOBILE_COLOUR, 6, ppc)?;
                    continue;
                }
                AgentKind::Uav => {}
            }
            let off = if uav_count > 1 {
                (uav as f64 - (uav_count - 1) as f64 / 2.0) * 0.12 * cell_m
            } else {
                0.0
            };
            let pts: Vec<(f64, f64)> = cells
                .iter()
                .map(|&c| {
                    let (x, y) = centre_m(m, c);
                    (x + off, y + off)
                })
                .collect();
            chart.draw_series(std::iter::once(PathElement::new(
                pts.clone(),
                colour.stroke_width(PATH_WIDTH),
            )))?;
            draw_arrows(&mut chart, m, &cells, off, colour, 10, ppc)?;
            if let (Some(&a), Some(&b)) = (pts.first(), pts.last()) {
                chart.draw_series(std::iter::once(
                    EmptyElement::at(a)
                        + Circle::new((0, 0), 7, colour.filled())
                        + Circle::new((0, 0), 7, BLACK.stroke_width(1)),
                ))?;
                chart.draw_series(std::iter::once(
                    EmptyElement::at(b)
                        + Rectangle::new([(-6, -6), (6, 6)], colour.filled())
                        + Rectangle::new([(-6, -6), (6, 6)], BLACK.stroke_width(1)),
                ))?;
            }
            uav += 1;
        }

        // Exchanges: a marker half-way between the partners; runs of
        // consecutive steps of one pair are labelled once ("12-15").
        let pos = |s: usize, i: usize| tr.steps[s][i].cell;
        let mut labelled = Vec::new();
        for (k, e) in tr.exchanges.iter().enumerate() {
            let (ax, ay) = centre_m(m, pos(e.step, e.a));
            let (bx, by) = centre_m(m, pos(e.step, e.b));
            let p = ((ax + bx) / 2.0, (ay + by) / 2.0);
            chart.draw_series(std::iter::once(
                EmptyElement::at(p)
                    + Circle::new((0, 0), EXCHANGE_RADIUS, EXCHANGE_COLOUR.filled())
                    + Circle::new((0, 0), EXCHANGE_RADIUS, BLACK.stroke_width(1)),
            ))?;
            let starts_run = !tr.exchanges[..k]
                .iter()
                .any(|o| o.a == e.a && o.b == e.b && o.step + 1 == e.step);
            if starts_run {
                let mut end = e.step;
                while tr
                    .exchanges
                    .iter()
                    .any(|o| o.a == e.a && o.b == e.b && o.step == end + 1)
                {
                    end += 1;
                }
                let label = if end > e.step {
                    format!("{}-{}", e.step, end)
                } else {
                    e.step.to_string()
                };
                // Exchanges at one place share one label ("16, 18").
                let same = labelled
                    .iter_mut()
                    .find(|(q, _): &&mut ((f64, f64), String)| {
                        (q.0 - p.0).abs() < 1e-6 && (q.1 - p.1).abs() < 1e-6
                    });
                match same {
                    Some((_, l)) => {
                        l.push_str(", ");
                        l.push_str(&label);
                    }
                    None => labelled.push((p, label)),
                }
            }
        }
        chart.draw_series(labelled.into_iter().map(|(p, label)| {
            EmptyElement::at(p)
                + Text::new(
                    label,
                    (7, -16),
                    ("sans-serif", 12).into_font().color(&BLACK),
                )
        }))?;

        draw_colour_bar(&bar_area, scale_top, map_h, margin)?;
        draw_map_legend(&legend_area, scene, ppc as f64 / cell_m, route.is_empty())
    })
}

/// Small arrowheads along a path, about `count` of them, pointing the way it
/// goes; `ppc`: pixels per cell (arrows stay under about 20 pixels).
fn draw_arrows<DB: DrawingBackend>(
    chart: &mut ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    m: &Mission,
    cells: &[Cell],
    off: f64,
    colour: RGBColor,
    count: usize,
    ppc: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    if cells.len() < 2 {
        return Ok(());
    }
    let moves = cells.len() - 1;
    let every = moves.div_ceil(count.max(1)).max(1);
    // Arrow sizes below are fractions of `s`: a cell, or less on large cells.
    let s = m.grid().cell_m() as f64 * (45.0 / ppc.max(1) as f64).min(1.0);
    let mut heads = Vec::new();
    for k in (every / 2..moves).step_by(every) {
        let (ax, ay) = centre_m(m, cells[k]);
        let (bx, by) = centre_m(m, cells[k + 1]);
        let (dx, dy) = (bx - ax, by - ay);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            continue;
        }
        let (ux, uy) = (dx / len, dy / len);
        let (mx, my) = ((ax + bx) / 2.0 + off, (ay + by) / 2.0 + off);
        let tip = (mx + ux * 0.18 * s, my + uy * 0.18 * s);
        let back = (mx - ux * 0.1 * s, my - uy * 0.1 * s);
        let l = (back.0 - uy * 0.12 * s, back.1 + ux * 0.12 * s);
        let r = (back.0 + uy * 0.12 * s, back.1 - ux * 0.12 * s);
        heads.push(Polygon::new(vec![tip, l, r], colour.filled()));
    }
    chart
        .draw_series(heads)
        .map_err(|e| anyhow::anyhow!("cannot draw: {e}"))?;
    Ok(())
}

/// The heat map's colour bar, `0..top` (POC per cell).
fn draw_colour_bar(
    area: &DrawingArea<SVGBackend, Shift>,
    top: f64,
    map_h: u32,
    margin: u32,
) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    // Align the bar with the map: same top margin, same height.
    let below = h.saturating_sub(margin + map_h);
    let mut bar = ChartBuilder::on(area)
        .margin_top(margin)
        .margin_bottom(below)
        .margin_left(8)
        .margin_right(4)
        .right_y_label_area_size(70)
        .build_cartesian_2d(0f64..1f64, 0f64..top)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_desc("POC per cell")
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .draw()?;
    let n = 100;
    bar.draw_series((0..n).map(|k| {
        let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        Rectangle::new(
            [(0.0, a * top), (1.0, b * top)],
            heat((a + b) / 2.0).filled(),
        )
    }))?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, 0.0), (1.0, top)],
        BLACK.stroke_width(1),
    )))?;
    Ok(())
}

/// The legend, metrics and scale bar beside the map. `px_per_m`: map scale.
fn draw_map_legend(
    area: &DrawingArea<SVGBackend, Shift>,
    scene: &MapScene,
    px_per_m: f64,
    no_route: bool,
) -> Result<()> {
    let tr = scene.trace;
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let bold = ("sans-serif", 15)
        .into_font()
        .style(FontStyle::Bold)
        .color(&BLACK);
    let x0 = 16i32;
    let mut y = 16i32;
    area.draw(&Text::new("Legend", (x0, y), bold.clone()))?;
    y += 26;
    let mut uav = 0usize;
    for (i, kind) in tr.kinds.iter().enumerate() {
        let colour = agent_colour(*kind, uav);
        match kind {
            AgentKind::Uav => {
                area.draw(&Rectangle::new(
                    [(x0, y + 5), (x0 + 28, y + 9)],
                    colour.filled(),
                ))?;
                let dz = scene.mission.altitude_m(i);
                area.draw(&Text::new(
                    format!("{} path (alt. {dz} m)", tr.names[i]),
                    (x0 + 38, y),
                    font.clone(),
                ))?;
                uav += 1;
            }
            AgentKind::MobileEntity if !no_route => {
                for k in 0..3 {
                    area.draw(&Rectangle::new(
                        [(x0 + k * 11, y + 6), (x0 + k * 11 + 7, y + 8)],
                        MOBILE_COLOUR.filled(),
                    ))?;
                }
                area.draw(&Text::new(
                    format!("{} route (mobile entity)", tr.names[i]),
                    (x0 + 38, y),
                    font.clone(),
                ))?;
            }
            AgentKind::StaticEntity => {
                area.draw(&Polygon::new(
                    vec![
                        (x0 + 14, y - 1),
                        (x0 + 18, y + 11),
                        (x0 + 8, y + 4),
                        (x0 + 20, y + 4),
                        (x0 + 10, y + 11),
                    ],
                    STATIC_COLOUR.filled(),
                ))?;
                area.draw(&Text::new(
                    format!("{} (static entity)", tr.names[i]),
                    (x0 + 38, y),
                    font.clone(),
                ))?;
            }
            AgentKind::MobileEntity => continue,
        }
        y += 22;
    }
    let grey = RGBColor(0x60, 0x60, 0x60);
    area.draw(&Circle::new((x0 + 14, y + 7), 7, grey.filled()))?;
    area.draw(&Text::new("start", (x0 + 38, y), font.clone()))?;
    y += 22;
    area.draw(&Rectangle::new(
        [(x0 + 8, y + 1), (x0 + 20, y + 13)],
        grey.filled(),
    ))?;
    area.draw(&Text::new("end", (x0 + 38, y), font.clone()))?;
    y += 22;
    area.draw(&Polygon::new(
        vec![(x0 + 22, y + 7), (x0 + 8, y), (x0 + 8, y + 14)],
        grey.filled(),
    ))?;
    area.draw(&Text::new(
        "direction of flight",
        (x0 + 38, y),
        font.clone(),
    ))?;
    y += 22;
    // One pixel larger than the markers, so that counting markers of
    // radius EXCHANGE_RADIUS counts the exchanges only.
    area.draw(&Circle::new(
        (x0 + 14, y + 7),
        EXCHANGE_RADIUS + 1,
        EXCHANGE_COLOUR.filled(),
    ))?;
    area.draw(&Circle::new(
        (x0 + 14, y + 7),
        EXCHANGE_RADIUS + 1,
        BLACK.stroke_width(1),
    ))?;
    area.draw(&Text::new(
        "exchange (label: step)",
        (x0 + 38, y),
        font.clone(),
    ))?;
    y += 22;
    area.draw(&Rectangle::new(
        [(x0 + 4, y), (x0 + 24, y + 14)],
        INVALID_COLOUR.filled(),
    ))?;
    area.draw(&Text::new("invalid cell", (x0 + 38, y), font.clone()))?;
    y += 36;

    // Metrics.
    let x = &tr.metrics;
    area.draw(&Text::new("Metrics", (x0, y), bold.clone()))?;
    y += 24;
    let lines = [
        ("J", format!("{:.4}", x.j)),
        ("E", format!("{:.4}", x.e)),
        ("TPOC", format!("{:.2} %", x.tpoc)),
        ("EP", format!("{:.3}", x.ep)),
        ("ETR", format!("{}", x.etr)),
        ("EART", format!("{:.2} steps", x.eart)),
        ("ETAK", format!("{:.4}", x.etak)),
        ("EIK", format!("{:.4}", x.eik)),
        ("steps", format!("{}", tr.len())),
        ("exchanges", format!("{}", tr.exchanges.len())),
    ];
    for (k, v) in lines {
        area.draw(&Text::new(k, (x0, y), font.clone()))?;
        area.draw(&Text::new(v, (x0 + 90, y), font.clone()))?;
        y += 20;
    }
    y += 18;

    // Scale bar.
    area.draw(&Text::new("Scale", (x0, y), bold))?;
    y += 26;
    let max_px = 250.0;
    let len_m = nice_length(max_px / px_per_m);
    let len_px = (len_m * px_per_m).round() as i32;
    area.draw(&Rectangle::new(
        [(x0, y), (x0 + len_px / 2, y + 6)],
        BLACK.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x0 + len_px / 2, y), (x0 + len_px, y + 6)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x0, y), (x0 + len_px, y + 6)],
        BLACK.stroke_width(1),
    ))?;
    let small = ("sans-serif", 12).into_font().color(&BLACK);
    area.draw(&Text::new("0", (x0, y + 10), small.clone()))?;
    area.draw(&Text::new(
        metres_label(len_m),
        (x0 + len_px, y + 10),
        small.pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    Ok(())
}

/// A tick label with three decimals, never `-0.000`.
fn fmt_tick(v: f64) -> String {
    let t = format!("{v:.3}");
    if t.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        t.trim_start_matches('-').to_string()
    } else {
        t
    }
}

/// A tick label with as many decimals as an axis spanning `span` needs.
fn fmt_scaled(v: f64, span: f64) -> String {
    let d = if span >= 50.0 {
        0
    } else if span >= 5.0 {
        1
    } else if span >= 0.5 {
        2
    } else {
        3
    };
    let t = format!("{v:.d$}");
    if t.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        t.trim_start_matches('-').to_string()
    } else {
        t
    }
}

/// Splits `(step, value)` samples at NaNs into runs that can be drawn as lines.
fn runs(values: impl Iterator<Item = (usize, f32)>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for (s, v) in values {
        if v.is_finite() {
            cur.push((s as f64, v as f64));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Plots every agent's VoM, CSI and EAK over the mission (three stacked
/// panels, one line per agent), with a vertical line at each step where an
/// exchange happens, into an SVG file at `path` (`-`: standard output),
/// never over one of `inputs`. `title`: the top line.
pub fn plot_series(path: &Path, inputs: &[&Path], trace: &Trace, title: &str) -> Result<()> {
    let (line1, line2) = title.split_once('\n').unwrap_or((title, ""));
    let n_steps = trace.len().max(2);
    let size = (1100u32, 1000u32);
    let exchange_steps: Vec<usize> = {
        let mut v: Vec<usize> = trace.exchanges.iter().map(|e| e.step).collect();
        v.dedup();
        v
    };
    write_svg(path, inputs, size, |root| {
        root.draw(&Text::new(
            line1.to_string(),
            (16, 10),
            ("sans-serif", 20).into_font().color(&BLACK),
        ))?;
        root.draw(&Text::new(
            line2.to_string(),
            (16, 36),
            ("sans-serif", 16).into_font().color(&BLACK),
        ))?;
        // Legend: one swatch per agent, then the exchange marker.
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        let mut x = 16i32;
        let mut uav = 0usize;
        for (i, kind) in trace.kinds.iter().enumerate() {
            let c = agent_colour(*kind, uav);
            if *kind == AgentKind::Uav {
                uav += 1;
            }
            root.draw(&Rectangle::new([(x, 72), (x + 24, 76)], c.filled()))?;
            root.draw(&Text::new(
                trace.names[i].clone(),
                (x + 30, 66),
                font.clone(),
            ))?;
            x += 110;
        }
        root.draw(&Rectangle::new(
            [(x, 64), (x + 3, 84)],
            EXCHANGE_COLOUR.filled(),
        ))?;
        root.draw(&Text::new(
            format!(
                "exchange ({} at {} steps)",
                trace.exchanges.len(),
                exchange_steps.len()
            ),
            (x + 10, 66),
            font,
        ))?;

        let (_, body) = root.split_vertically(92);
        let panels = body.split_evenly((3, 1));
        type Pick = fn(&crate::trace::AgentSample) -> f32;
        let specs: [(&str, Pick); 3] = [
            ("VoM (reporting urgency)", |a| a.vom),
            ("CSI (best link)", |a| a.csi),
            ("EAK (mean known P_detect)", |a| a.eak),
        ];
        for (k, (panel, (label, pick))) in panels.iter().zip(specs).enumerate() {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for row in &trace.steps {
                for a in row.iter().filter(|a| a.active) {
                    let v = pick(a) as f64;
                    if v.is_finite() {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
            }
            if !lo.is_finite() {
                (lo, hi) = (0.0, 1.0);
            }
            if k == 2 {
                lo = lo.min(0.0);
            }
            let pad = ((hi - lo) * 0.06).max(1e-6);
            let (lo, hi) = (lo - pad, hi + pad);
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .margin_right(24)
                .x_label_area_size(if k == 2 { 44 } else { 24 })
                .y_label_area_size(80)
                .build_cartesian_2d(0f64..(n_steps - 1) as f64, lo..hi)?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(RGBColor(0xEE, 0xEE, 0xEE))
                .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD))
                .y_desc(label)
                .label_style(("sans-serif", 12))
                .axis_desc_style(("sans-serif", 14))
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| fmt_tick(*v));
            if k == 2 {
                mesh.x_desc("step");
            }
            mesh.draw()?;
            for &s in &exchange_steps {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(s as f64, lo), (s as f64, hi)],
                    EXCHANGE_COLOUR.mix(0.8).stroke_width(1),
                )))?;
            }
            let mut uav = 0usize;
            for (i, kind) in trace.kinds.iter().enumerate() {
                let c = agent_colour(*kind, uav);
                if *kind == AgentKind::Uav {
                    uav += 1;
                }
                let values = trace.steps.iter().enumerate().map(|(s, row)| {
                    let a = &row[i];
                    (s, if a.active { pick(a) } else { f32::NAN })
                });
                for run in runs(values) {
                    chart.draw_series(LineSeries::new(run, c.stroke_width(SERIES_WIDTH)))?;
                }
            }
        }
        Ok(())
    })
}

/// One row (use case) of an experiment chart.
#[derive(Clone, Debug, PartialEq)]
pub struct ChartRow {
    /// The row's name, for the legend.
    pub name: String,
    /// Trials the statistics are over.
    pub trials: usize,
    /// `(mean, sd)` of each metric, in the chart's column order.
    pub values: Vec<(f64, f64)>,
}

/// The error bar of a bar of mean `mean` and sample standard deviation `sd`
/// over `trials` trials: `(mean - sd, mean + sd)`, or none below 2 trials
/// (the sample standard deviation is undefined there: the table prints
/// `±n/a`), nor for an `sd` that is not finite and above 0 (a bar of no length).
pub fn error_bar(mean: f64, sd: f64, trials: usize) -> Option<(f64, f64)> {
    (trials >= 2 && mean.is_finite() && sd.is_finite() && sd > 0.0)
        .then_some((mean - sd, mean + sd))
}

/// Draws an experiment's results: one panel per metric, one bar per row
/// (use case) with its mean and an error bar of ± one standard deviation
/// where [`error_bar`] gives one. `metrics` names the columns; each row has
/// a `(mean, sd)` per metric.
pub fn experiment_chart(
    path: &Path,
    title: &str,
    metrics: &[&str],
    rows: &[ChartRow],
) -> Result<()> {
    if rows.is_empty() || metrics.is_empty() {
        bail!("nothing to plot: no rows or no metrics");
    }
    let cols = 4usize.min(metrics.len());
    let panel_rows = metrics.len().div_ceil(cols);
    let legend_rows = rows.len().div_ceil(4) as u32;
    let (w, ph) = (1200u32, 300u32);
    let size = (w, 60 + ph * panel_rows as u32 + 30 * legend_rows + 20);
    write_svg(path, &[], size, |root| {
        root.draw(&Text::new(
            title.to_string(),
            (16, 12),
            ("sans-serif", 20).into_font().color(&BLACK),
        ))?;
        let (_, body) = root.split_vertically(50);
        let (grid_area, legend) = body.split_vertically(ph * panel_rows as u32);
        let panels = grid_area.split_evenly((panel_rows, cols));
        let n = rows.len() as f64;
        for (k, name) in metrics.iter().enumerate() {
            let vals: Vec<(f64, Option<(f64, f64)>)> = rows
                .iter()
                .map(|r| {
                    let (mean, sd) = r.values.get(k).copied().unwrap_or((f64::NAN, f64::NAN));
                    (mean, error_bar(mean, sd, r.trials))
                })
                .collect();
            // The panel spans every bar and every error bar drawn.
            let ends = vals
                .iter()
                .filter(|(m, _)| m.is_finite())
                .map(|&(m, bar)| bar.unwrap_or((m, m)));
            let lo = ends.clone().map(|(a, _)| a).fold(0.0f64, f64::min);
            let hi = ends.map(|(_, b)| b).fold(0.0f64, f64::max);
            let span = (hi - lo).max(1e-9);
            let (lo, hi) = (
                if lo < 0.0 { lo - 0.08 * span } else { 0.0 },
                hi + 0.1 * span,
            );
            let mut chart = ChartBuilder::on(&panels[k])
                .margin(12)
                .caption(*name, ("sans-serif", 16))
                .x_label_area_size(8)
                .y_label_area_size(62)
                .build_cartesian_2d(0f64..n, lo..hi)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .disable_x_axis()
                .light_line_style(RGBColor(0xF0, 0xF0, 0xF0))
                .label_style(("sans-serif", 12))
                .y_label_formatter(&|v| fmt_scaled(*v, hi - lo))
                .draw()?;
            for (r, &(mean, bar)) in vals.iter().enumerate() {
                if !mean.is_finite() {
                    continue;
                }
                let x = r as f64;
                let c = BAR_COLOURS[r % BAR_COLOURS.len()];
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x + 0.12, 0.0), (x + 0.88, mean)],
                    c.filled(),
                )))?;
                if let Some((a, b)) = bar {
                    let mid = x + 0.5;
                    chart.draw_series([
                        PathElement::new(vec![(mid, a), (mid, b)], BLACK.stroke_width(1)),
                        PathElement::new(
                            vec![(mid - 0.18, a), (mid + 0.18, a)],
                            BLACK.stroke_width(1),
                        ),
                        PathElement::new(
                            vec![(mid - 0.18, b), (mid + 0.18, b)],
                            BLACK.stroke_width(1),
                        ),
                    ])?;
                }
            }
        }
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        for (r, ChartRow { name, .. }) in rows.iter().enumerate() {
            let (col, line) = ((r % 4) as i32, (r / 4) as i32);
            let (x, y) = (30 + col * 290, 8 + line * 30);
            let c = BAR_COLOURS[r % BAR_COLOURS.len()];
            legend.draw(&Rectangle::new([(x, y), (x + 18, y + 14)], c.filled()))?;
            legend.draw(&Text::new(name.clone(), (x + 26, y), font.clone()))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(880.0), 500.0);
        assert_eq!(nice_length(1999.0), 1000.0);
        assert_eq!(nice_length(2000.0), 2000.0);
        assert_eq!(metres_label(1000.0), "1 km");
        assert_eq!(metres_label(500.0), "500 m");
    }

    /// One trial has no sample standard deviation: no error bar, as the
    /// table's `±n/a`, whatever sd is passed; from 2 trials `mean ± sd`,
    /// unless sd is 0 (identical trials) or not a number.
    #[test]
    fn error_bars_need_two_trials_and_a_spread() {
        assert_eq!(error_bar(0.25, 0.0, 1), None);
        assert_eq!(error_bar(0.25, 0.1, 1), None);
        assert_eq!(error_bar(0.25, 0.1, 0), None);
        assert_eq!(error_bar(0.5, 0.25, 2), Some((0.25, 0.75)));
        assert_eq!(error_bar(-1.0, 0.5, 5), Some((-1.5, -0.5)));
        assert_eq!(error_bar(0.25, 0.0, 5), None);
        assert_eq!(error_bar(0.25, f64::NAN, 5), None);
        assert_eq!(error_bar(f64::NAN, 0.1, 5), None);
    }

    #[test]
    fn runs_split_at_nan() {
        let r = runs([(0, 1.0), (1, f32::NAN), (2, 2.0), (3, 3.0)].into_iter());
        assert_eq!(r, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
