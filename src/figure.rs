//! The house style for figures, and the one place that renders them: PNG (1800 px
//! wide) and SVG of one or more panels, with a legend outside the data and error
//! bars where a series has them. Every figure calsim writes (`report::plots`,
//! `cell::plots`, study reports) is built as data here and drawn by [`draw`].
//!
//! Building blocks, in the order a caller meets them:
//!
//! - [`Point`] (x, y and an optional interval on y) and [`Series`] (a labelled
//!   line and/or markers; [`Series::line`], [`Series::markers`], [`Series::with_errors`]);
//! - [`Axis`] (label, [`Scale::Linear`] or [`Scale::Log`], optional fixed range);
//! - [`Panel`] (axes, series, a short title such as "x");
//! - [`Figure`] (file stem, panels, columns, shared y range) and [`draw`], which
//!   writes `<stem>.png` and `<stem>.svg`.
//!
//! The style rules the renderer applies, so callers need not: ticks at round
//! values printed without float noise (0, 10, 20, 30; 0.45), powers of ten on
//! log axes printed as 10⁻¹³; one colour per series label across every panel;
//! the legend in its own strip to the right of the panels, and none when the
//! figure has a single label; lines clipped to the plotting area in both
//! backends; the bundled DejaVu Sans font (no system fonts needed).
//!
//! Helpers other modules may call on their own: [`format_tick`], [`superscript`],
//! [`linear_ticks`], [`grid_shape`], [`colour`], [`clip_polyline`].

use crate::{Error, Result};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The one font family every figure uses; registered from the bundled bytes.
pub const FONT: &str = "sans-serif";

/// SVG canvas in its own units; the PNG is drawn [`PNG_SCALE`] times larger.
pub const BASE_SIZE: (u32, u32) = (900, 600);

/// PNG pixels per SVG unit: 1800 × 1200 px for a single-panel figure, which prints
/// at 300 dpi as 6 × 4 inches.
pub const PNG_SCALE: u32 = 2;

static FONT_ONCE: Once = Once::new();

/// Register DejaVu Sans as [`FONT`] (plotters' ab_glyph backend has no system fonts).
pub fn register_fonts() {
    FONT_ONCE.call_once(|| {
        // Registration fails only on unparsable font bytes; the bundled font parses.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// One data point with an optional interval on y (absolute bounds, e.g. a 95 % interval).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    /// (lower, upper) bounds of y, drawn as an error bar.
    pub y_interval: Option<(f64, f64)>,
}

impl From<(f64, f64)> for Point {
    fn from((x, y): (f64, f64)) -> Self {
        Point {
            x,
            y,
            y_interval: None,
        }
    }
}

/// A labelled series. Series with the same label share a colour in every panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<Point>,
    /// Join the points with a line.
    pub line: bool,
    /// Draw a marker at every point.
    pub markers: bool,
}

impl Series {
    /// A line without markers (histories, discharge curves).
    pub fn line(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points: points.into_iter().map(Point::from).collect(),
            line: true,
            markers: false,
        }
    }

    /// A line with a marker at each point (values per calendering degree).
    pub fn markers(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Series {
            markers: true,
            ..Series::line(label, points)
        }
    }

    /// Points with error bars, joined by a line: (x, y, lower, upper).
    pub fn with_errors(
        label: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64, f64, f64)>,
    ) -> Self {
        Series {
            label: label.into(),
            points: points
                .into_iter()
                .map(|(x, y, lo, hi)| Point {
                    x,
                    y,
                    y_interval: Some((lo, hi)),
                })
                .collect(),
            line: true,
            markers: true,
        }
    }
}

/// Linear or logarithmic (base 10) axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    #[default]
    Linear,
    Log,
}

/// One axis: its label (with the unit, e.g. "porosity ε (–)") and scale.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    /// Fixed range (data units); `None`: the data's range with a margin.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            ..Axis::default()
        }
    }

    pub fn log(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Log,
            range: None,
        }
    }

    /// The same axis with a fixed range.
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    /// Map a data value to the drawn coordinate (log10 on a log axis); `None` when the
    /// value cannot be drawn (non-finite, or not positive on a log axis).
    pub fn to_plot(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log => (v.is_finite() && v > 0.0).then(|| v.log10()),
        }
    }
}

/// A point in plot coordinates: x, y and the y interval.
type PlotPoint = (f64, f64, Option<(f64, f64)>);

/// One frame of a figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Short title above the frame ("x", "flow along y", a case name); empty for none.
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Panel {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
        }
    }

    /// The drawable points of `s` in plot coordinates (with their intervals).
    fn plot_points(&self, s: &Series) -> Vec<PlotPoint> {
        s.points
            .iter()
            .filter_map(|p| {
                let x = self.x.to_plot(p.x)?;
                let y = self.y.to_plot(p.y)?;
                let iv = p
                    .y_interval
                    .and_then(|(lo, hi)| Some((self.y.to_plot(lo)?, self.y.to_plot(hi)?)));
                Some((x, y, iv))
            })
            .collect()
    }

    /// Whether any series has a drawable point.
    pub fn has_data(&self) -> bool {
        self.series.iter().any(|s| !self.plot_points(s).is_empty())
    }
}

/// A figure: one or more panels on a grid, one legend for all of them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// File name without extension.
    pub stem: String,
    pub panels: Vec<Panel>,
    /// Panels per row; 0 = [`grid_shape`]'s choice.
    pub columns: usize,
    /// Use one y range for every panel (compare panels by eye).
    pub share_y: bool,
}

impl Figure {
    /// A one-panel figure.
    pub fn single(stem: impl Into<String>, panel: Panel) -> Self {
        Figure {
            stem: stem.into(),
            panels: vec![panel],
            columns: 1,
            share_y: false,
        }
    }

    /// Whether any panel has data.
    pub fn has_data(&self) -> bool {
        self.panels.iter().any(Panel::has_data)
    }

    /// The distinct series labels in order of first appearance (the legend).
    pub fn labels(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for p in &self.panels {
            for s in &p.series {
                if !p.plot_points(s).is_empty() && !out.contains(&s.label) {
                    out.push(s.label.clone());
                }
            }
        }
        out
    }

    /// Drop panels without data and series without drawable points.
    pub fn prune(mut self) -> Self {
        for p in &mut self.panels {
            let keep: Vec<Series> = p
                .series
                .iter()
                .filter(|s| !p.plot_points(s).is_empty())
                .cloned()
                .collect();
            p.series = keep;
        }
        self.panels.retain(|p| !p.series.is_empty());
        self
    }
}

/// Colour-blind-safe colours (Okabe–Ito), then plotters' palette.
pub fn colour(i: usize) -> RGBColor {
    const OKABE_ITO: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 0, 0),
    ];
    if i < OKABE_ITO.len() {
        OKABE_ITO[i]
    } else {
        let c = Palette99::pick(i).to_rgba();
        RGBColor(c.0, c.1, c.2)
    }
}

/// Rows and columns for `n` panels: one row up to three, then as square as possible.
pub fn grid_shape(n: usize, columns: usize) -> (usize, usize) {
    let n = n.max(1);
    let cols = if columns > 0 {
        columns.min(n)
    } else if n <= 3 {
        n
    } else {
        (n as f64).sqrt().ceil() as usize
    };
    (n.div_ceil(cols), cols)
}

/// `n` in Unicode superscript digits ("⁻¹³").
pub fn superscript(n: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Round tick values for a linear range: steps of 1, 2, 2.5 or 5 × 10ᵏ, about
/// `target` intervals, only values inside [lo, hi].
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            // Snap values within float noise of zero.
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// Decimals that print every tick of `ticks` exactly (0 for 0, 10, 20; 2 for 0.25).
fn tick_decimals(ticks: &[f64]) -> usize {
    (0..=8)
        .find(|d| {
            let f = 10f64.powi(*d as i32);
            ticks
                .iter()
                .all(|t| ((t * f).round() - t * f).abs() < 1e-6 * f.max(1.0))
        })
        .unwrap_or(8)
}

/// A tick label: a power of ten (10⁻¹³) on a log axis, where `v` is the exponent;
/// on a linear axis `v` with `decimals` decimals (never "-0").
pub fn format_tick(v: f64, scale: Scale, decimals: usize) -> String {
    match scale {
        Scale::Log => {
            let n = v.round() as i64;
            match n {
                0 => "1".into(),
                1 => "10".into(),
                _ => format!("10{}", superscript(n)),
            }
        }
        Scale::Linear => {
            let s = format!("{v:.decimals$}");
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                format!("{:.decimals$}", 0.0)
            } else {
                s.replace('-', "−")
            }
        }
    }
}

/// Clip a polyline to the rectangle [x0, x1] × [y0, y1] (Liang–Barsky per segment);
/// returns the visible pieces. The PNG backend does not clip wide strokes to the
/// plotting area, so every line is clipped before it is drawn.
pub fn clip_polyline(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1;
    if points.len() == 1 && inside(points[0]) {
        return vec![points.to_vec()];
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x.0),
            (dx, x.1 - a.0),
            (-dy, a.1 - y.0),
            (dy, y.1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t1 - t0 <= 1e-12 {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if current.last() != Some(&pa) {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            current.push(pa);
        }
        current.push(pb);
        if t1 < 1.0 {
            pieces.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// Range of `vals` with a 6 % margin (a single value gets ±10 % or ±1).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        let w = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        return (lo - w, hi + w);
    }
    let m = 0.06 * (hi - lo);
    (lo - m, hi + m)
}

/// The drawn range of one axis of a panel (plot coordinates).
fn axis_range(axis: &Axis, vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    if let Some((lo, hi)) = axis.range {
        let (a, b) = (axis.to_plot(lo)?, axis.to_plot(hi)?);
        return (b > a).then_some((a, b));
    }
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo > hi {
        return None;
    }
    Some(match axis.scale {
        // Whole decades, so a log axis carries at least two labelled powers of ten.
        Scale::Log => {
            let l = lo.floor();
            let h = hi.ceil().max(l + 1.0);
            (l, h)
        }
        Scale::Linear => padded(lo, hi),
    })
}

/// Major ticks and minor (log: 2…9 × 10ᵏ) positions of an axis over `range`.
fn ticks(axis: &Axis, range: (f64, f64), target: usize) -> (Vec<f64>, Vec<f64>) {
    match axis.scale {
        Scale::Linear => (linear_ticks(range.0, range.1, target), Vec::new()),
        Scale::Log => {
            let (l, h) = (range.0.floor() as i64, range.1.ceil() as i64);
            let decades: Vec<f64> = (l..=h)
                .map(|k| k as f64)
                .filter(|k| *k >= range.0 - 1e-9 && *k <= range.1 + 1e-9)
                .collect();
            // Many decades: label every second or third one.
            let every = decades.len().div_ceil(target.max(1) + 1).max(1);
            let major: Vec<f64> = decades
                .iter()
                .copied()
                .filter(|k| (k.round() as i64).rem_euclid(every as i64) == 0)
                .collect();
            let minor: Vec<f64> = (l..=h)
                .flat_map(|k| (2..10).map(move |m| k as f64 + (m as f64).log10()))
                .filter(|v| *v > range.0 && *v < range.1)
                .collect();
            (major, minor)
        }
    }
}

/// A linear coordinate in plot units whose ticks are the ones this module chose
/// (plotters' own float coordinates pick their ticks and cannot be told which).
#[derive(Debug, Clone)]
struct Ticked {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let span = self.hi - self.lo;
        if span == 0.0 {
            return (limit.0 + limit.1) / 2;
        }
        let t = ((*v - self.lo) / span).clamp(-10.0, 11.0);
        limit.0 + ((limit.1 - limit.0) as f64 * t).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Draw `fig` as `<dir>/<stem>.png` (1800 px wide for one panel, more for grids) and
/// `<dir>/<stem>.svg`; returns both paths. A figure without data is an error.
pub fn draw(fig: &Figure, dir: &Path) -> Result<Vec<PathBuf>> {
    register_fonts();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let (w, h) = canvas(fig);
    let png = dir.join(format!("{}.png", fig.stem));
    render(
        fig,
        BitMapBackend::new(&png, (w * PNG_SCALE, h * PNG_SCALE)).into_drawing_area(),
        PNG_SCALE as f64,
    )
    .map_err(|e| draw_err(&png, e))?;
    let svg = dir.join(format!("{}.svg", fig.stem));
    render(fig, SVGBackend::new(&svg, (w, h)).into_drawing_area(), 1.0)
        .map_err(|e| draw_err(&svg, e))?;
    Ok(vec![png, svg])
}

fn draw_err(path: &Path, e: String) -> Error {
    Error::io(
        path,
        std::io::Error::other(format!("cannot draw the figure: {e}")),
    )
}

/// Legend strip width (SVG units) for `labels`, 0 when there is no legend.
fn legend_width(labels: &[String]) -> u32 {
    if labels.len() < 2 {
        return 0;
    }
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    // DejaVu Sans at 15 px averages about 8.5 px per character.
    (60 + chars * 9).clamp(110, 320)
}

/// Canvas size (SVG units): 900 × 600 for one panel; panels of 450 × 380 in a grid.
fn canvas(fig: &Figure) -> (u32, u32) {
    let legend = legend_width(&fig.labels());
    if fig.panels.len() <= 1 {
        return (BASE_SIZE.0 + legend.saturating_sub(60), BASE_SIZE.1);
    }
    let (rows, cols) = grid_shape(fig.panels.len(), fig.columns);
    (cols as u32 * 450 + legend, rows as u32 * 380)
}

/// Render `fig` on a drawing area; `k` scales every size (fonts, strokes, margins).
pub fn render<DB: DrawingBackend>(
    fig: &Figure,
    root: DrawingArea<DB, Shift>,
    k: f64,
) -> std::result::Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let px = |v: f64| (v * k).round() as i32;
    root.fill(&WHITE).map_err(|x| e(&x))?;
    if !fig.has_data() {
        return Err("no data to draw".into());
    }
    let labels = fig.labels();
    let legend_w = legend_width(&labels);
    let (w, _) = root.dim_in_pixel();
    let (plots, legend) = root.split_horizontally(w as i32 - px(legend_w as f64));
    let (rows, cols) = grid_shape(fig.panels.len(), fig.columns);
    let areas = plots.split_evenly((rows, cols));

    // A shared y range over every panel, when asked.
    let shared_y = if fig.share_y {
        let mut all = Vec::new();
        for p in &fig.panels {
            for s in &p.series {
                for (_, y, iv) in p.plot_points(s) {
                    all.push(y);
                    if let Some((lo, hi)) = iv {
                        all.extend([lo, hi]);
                    }
                }
            }
        }
        fig.panels
            .first()
            .and_then(|p| axis_range(&p.y, all.into_iter()))
    } else {
        None
    };

    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(panel, area, k, shared_y, &labels)?;
    }
    if !labels.is_empty() && legend_w > 0 {
        draw_legend(&legend, &labels, fig, k)?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Whether series `label` draws markers in any panel of `fig`.
fn label_has_markers(fig: &Figure, label: &str) -> bool {
    fig.panels
        .iter()
        .flat_map(|p| &p.series)
        .any(|s| s.label == label && s.markers)
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &[String],
    fig: &Figure,
    k: f64,
) -> std::result::Result<(), String> {
    let px = |v: f64| (v * k).round() as i32;
    let font = (FONT, 15.0 * k).into_font().color(&BLACK);
    let top = px(if fig.panels.len() > 1 { 40.0 } else { 60.0 });
    for (i, l) in labels.iter().enumerate() {
        let c = colour(i);
        let y = top + px(26.0 * i as f64);
        let x = px(10.0);
        area.draw(&PathElement::new(
            vec![(x, y), (x + px(28.0), y)],
            c.stroke_width(px(2.0).max(1) as u32),
        ))
        .map_err(|e| e.to_string())?;
        if label_has_markers(fig, l) {
            area.draw(&Circle::new((x + px(14.0), y), px(4.0), c.filled()))
                .map_err(|e| e.to_string())?;
        }
        area.draw(&Text::new(
            l.clone(),
            (x + px(36.0), y - px(8.0)),
            font.clone(),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    k: f64,
    shared_y: Option<(f64, f64)>,
    labels: &[String],
) -> std::result::Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let px = |v: f64| (v * k).round() as u32;
    let pts: Vec<Vec<PlotPoint>> = panel.series.iter().map(|s| panel.plot_points(s)).collect();
    let Some(xr) = axis_range(&panel.x, pts.iter().flatten().map(|p| p.0)) else {
        return Ok(());
    };
    let yr = match shared_y {
        Some(r) => r,
        None => {
            let ys = pts.iter().flatten().flat_map(|(_, y, iv)| {
                let mut v = vec![*y];
                if let Some((lo, hi)) = iv {
                    v.extend([*lo, *hi]);
                }
                v
            });
            match axis_range(&panel.y, ys) {
                Some(r) => r,
                None => return Ok(()),
            }
        }
    };
    let (x_major, x_minor) = ticks(&panel.x, xr, 6);
    let (y_major, y_minor) = ticks(&panel.y, yr, 7);
    let xd = tick_decimals(&x_major);
    let yd = tick_decimals(&y_major);
    let y_label_chars = y_major
        .iter()
        .map(|v| format_tick(*v, panel.y.scale, yd).chars().count())
        .max()
        .unwrap_or(3) as f64;

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(px(if panel.title.is_empty() { 16.0 } else { 8.0 }))
        .margin_right(px(20.0))
        .margin_left(px(8.0))
        .margin_bottom(px(8.0))
        .x_label_area_size(px(52.0))
        .y_label_area_size(px(38.0 + 9.0 * y_label_chars));
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, 18.0 * k));
    }
    let mut chart = builder
        .build_cartesian_2d(
            Ticked {
                lo: xr.0,
                hi: xr.1,
                major: x_major.clone(),
                minor: x_minor,
            },
            Ticked {
                lo: yr.0,
                hi: yr.1,
                major: y_major.clone(),
                minor: y_minor,
            },
        )
        .map_err(|x| e(&x))?;
    let x_fmt = |v: &f64| format_tick(*v, panel.x.scale, xd);
    let y_fmt = |v: &f64| format_tick(*v, panel.y.scale, yd);
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .label_style((FONT, 15.0 * k))
        .axis_desc_style((FONT, 16.0 * k))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(200, 200, 200).stroke_width(px(1.0).max(1)))
        .light_line_style(RGBColor(236, 236, 236).stroke_width(px(1.0).max(1)))
        .axis_style(BLACK.stroke_width(px(1.0).max(1)))
        .set_all_tick_mark_size(px(5.0))
        .draw()
        .map_err(|x| e(&x))?;

    let stroke = px(2.0).max(1);
    let radius = (4.0 * k).round() as i32;
    for (s, p) in panel.series.iter().zip(&pts) {
        let ci = labels.iter().position(|l| *l == s.label).unwrap_or(0);
        let c = colour(ci);
        let xy: Vec<(f64, f64)> = p.iter().map(|q| (q.0, q.1)).collect();
        if s.line {
            for piece in clip_polyline(&xy, xr, yr) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        piece,
                        c.stroke_width(stroke),
                    )))
                    .map_err(|x| e(&x))?;
            }
        }
        for (x, _, iv) in p {
            if let Some((lo, hi)) = iv {
                for piece in clip_polyline(&[(*x, *lo), (*x, *hi)], xr, yr) {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            piece,
                            c.stroke_width(px(1.5).max(1)),
                        )))
                        .map_err(|x| e(&x))?;
                }
                // Caps: short horizontal strokes in pixels at both ends.
                let cap = (5.0 * k).round() as i32;
                for end in [lo, hi] {
                    if *end >= yr.0 && *end <= yr.1 {
                        chart
                            .draw_series(std::iter::once(
                                EmptyElement::at((*x, *end))
                                    + PathElement::new(
                                        vec![(-cap, 0), (cap, 0)],
                                        c.stroke_width(px(1.5).max(1)),
                                    ),
                            ))
                            .map_err(|x| e(&x))?;
                    }
                }
            }
        }
        if s.markers {
            let inside = xy
                .iter()
                .filter(|q| q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1);
            chart
                .draw_series(inside.map(|q| Circle::new(*q, radius, c.filled())))
                .map_err(|x| e(&x))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_print_without_noise() {
        assert_eq!(linear_ticks(-1.8, 31.8, 6), [0.0, 10.0, 20.0, 30.0]);
        let t = linear_ticks(0.27, 0.49, 6);
        let d = tick_decimals(&t);
        let labels: Vec<String> = t
            .iter()
            .map(|v| format_tick(*v, Scale::Linear, d))
            .collect();
        assert_eq!(labels, ["0.30", "0.35", "0.40", "0.45"]);
        assert_eq!(format_tick(-0.0, Scale::Linear, 1), "0.0");
        assert_eq!(format_tick(-13.0, Scale::Log, 0), "10⁻¹³");
        assert_eq!(format_tick(0.0, Scale::Log, 0), "1");
        assert_eq!(superscript(-120), "⁻¹²⁰");
        assert_eq!(tick_decimals(&[0.0, 2.5, 5.0]), 1);
    }

    #[test]
    fn log_axes_span_whole_decades() {
        let a = Axis::log("K");
        let r = axis_range(&a, [1.8e-14f64, 5.8e-13].iter().map(|v| v.log10())).unwrap();
        assert_eq!(r, (-14.0, -12.0));
        let (major, minor) = ticks(&a, r, 6);
        assert_eq!(major, [-14.0, -13.0, -12.0]);
        assert_eq!(minor.len(), 16);
        assert_eq!(a.to_plot(0.0), None);
    }

    #[test]
    fn lines_are_clipped_to_the_frame() {
        let pieces = clip_polyline(
            &[(0.0, 0.0), (2.0, 2.0), (4.0, 0.0)],
            (0.0, 3.0),
            (0.0, 1.0),
        );
        assert_eq!(pieces, vec![vec![(0.0, 0.0), (1.0, 1.0)]]);
        let all = clip_polyline(
            &[(0.5, 0.5), (0.6, 0.6), (0.7, 0.2)],
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(all, vec![vec![(0.5, 0.5), (0.6, 0.6), (0.7, 0.2)]]);
        // Leaving and re-entering gives two pieces.
        let two = clip_polyline(
            &[(0.0, 0.5), (1.0, 2.0), (2.0, 0.5)],
            (0.0, 2.0),
            (0.0, 1.0),
        );
        assert_eq!(two.len(), 2);
    }

    #[test]
    fn error_bars_panels_and_log_ticks_render() {
        let t = tempfile::tempdir().unwrap();
        let mut a = Panel::new("x", Axis::linear("degree (%)"), Axis::log("K (m²)"));
        a.series.push(Series::with_errors(
            "mean ± 95 %",
            [(0.0, 5e-13, 4e-13, 6e-13), (10.0, 2e-13, 1.5e-13, 2.5e-13)],
        ));
        a.series.push(Series::markers(
            "one packing",
            [(0.0, 5.5e-13), (10.0, 0.0)],
        ));
        let mut b = a.clone();
        b.title = "y".into();
        let fig = Figure {
            stem: "k".into(),
            panels: vec![a, b],
            columns: 0,
            share_y: true,
        };
        assert_eq!(fig.labels(), ["mean ± 95 %", "one packing"]);
        let files = draw(&fig, t.path()).unwrap();
        assert_eq!(files.len(), 2);
        let png = image_width(&files[0]);
        assert!(png >= 1800, "{png}");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(
            svg.contains("10⁻¹³") && svg.contains("mean ± 95 %"),
            "{svg}"
        );
        let empty = Figure::single("e", Panel::new("", Axis::linear("a"), Axis::log("b")));
        assert!(draw(&empty, t.path()).is_err());
    }

    fn image_width(p: &Path) -> u32 {
        let b = std::fs::read(p).unwrap();
        assert_eq!(&b[1..4], b"PNG");
        u32::from_be_bytes(b[16..20].try_into().unwrap())
    }

    #[test]
    fn grids_and_legends() {
        assert_eq!(grid_shape(3, 0), (1, 3));
        assert_eq!(grid_shape(4, 0), (2, 2));
        assert_eq!(grid_shape(9, 0), (3, 3));
        assert_eq!(grid_shape(5, 2), (3, 2));
        assert_eq!(legend_width(&["one".into()]), 0);
        assert!(legend_width(&["a".into(), "b".into()]) > 0);
    }
}
