//! The cell-model figures (seed Figs. 16–17), PNG and SVG, plotters with the
//! bundled DejaVu Sans font:
//!
//! - `cell_discharge`: terminal voltage vs discharged capacity, one line per degree (Fig. 16c);
//! - `cell_surface_temperature_history`: pouch surface temperature vs time per degree (Fig. 16a);
//! - `cell_temperature_history`: mean cell temperature vs time per degree (Fig. 16b);
//! - `cell_dod`: depth of discharge at cut-off vs degree (Fig. 17b);
//! - `cell_temperature`: maximum mean and surface temperature vs degree (Fig. 17a).
//!
//! Several runs (e.g. particle sizes) overlay: one colour per run, the legend names it.

use crate::model::CellResult;
use crate::{Error, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// One labelled set of results (one case / particle size), one result per degree.
#[derive(Debug, Clone)]
pub struct CellRun {
    pub label: String,
    pub results: Vec<CellResult>,
}

/// One line of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSeries {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub markers: bool,
}

/// A figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct CellFigure {
    pub stem: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<CellSeries>,
}

const FONT: &str = "sans-serif";
static FONT_ONCE: Once = Once::new();

fn register_fonts() {
    FONT_ONCE.call_once(|| {
        // Fails only on unparsable bytes; the bundled font parses.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The four figures' data for `runs`.
pub fn cell_figures(runs: &[CellRun]) -> Vec<CellFigure> {
    let multi = runs.len() > 1;
    let label = |run: &CellRun, what: String| {
        if multi {
            format!("{} {what}", run.label)
        } else {
            what
        }
    };
    let mut discharge = Vec::new();
    let mut history = Vec::new();
    let mut surface = Vec::new();
    let mut dod = Vec::new();
    let mut temp = Vec::new();
    for run in runs {
        for r in &run.results {
            let deg = format!("{} %", r.degree_pct);
            discharge.push(CellSeries {
                label: label(run, deg.clone()),
                points: r
                    .discharged_ah
                    .iter()
                    .copied()
                    .zip(r.voltage_v.iter().copied())
                    .collect(),
                markers: false,
            });
            if r.surface_temperature_c.len() == r.time_s.len() {
                surface.push(CellSeries {
                    label: label(run, deg.clone()),
                    points: r
                        .time_s
                        .iter()
                        .copied()
                        .zip(r.surface_temperature_c.iter().copied())
                        .collect(),
                    markers: false,
                });
            }
            history.push(CellSeries {
                label: label(run, deg),
                points: r
                    .time_s
                    .iter()
                    .copied()
                    .zip(r.temperature_c.iter().copied())
                    .collect(),
                markers: false,
            });
        }
        let engine = run
            .results
            .first()
            .map(|r| r.engine.clone())
            .unwrap_or_default();
        dod.push(CellSeries {
            label: label(run, engine.clone()),
            points: run
                .results
                .iter()
                .map(|r| (r.degree_pct, 100.0 * r.dod))
                .collect(),
            markers: true,
        });
        temp.push(CellSeries {
            label: label(run, format!("{engine} mean")),
            points: run
                .results
                .iter()
                .map(|r| (r.degree_pct, r.t_mean_max_c))
                .collect(),
            markers: true,
        });
        let faces: Vec<(f64, f64)> = run
            .results
            .iter()
            .filter_map(|r| r.t_surface_max_c.map(|t| (r.degree_pct, t)))
            .collect();
        if !faces.is_empty() {
            temp.push(CellSeries {
                label: label(run, format!("{engine} surface")),
                points: faces,
                markers: true,
            });
        }
    }
    let deg = "calendering degree (%)".to_string();
    vec![
        CellFigure {
            stem: "cell_discharge".into(),
            title: "Discharge curves".into(),
            x_label: "discharged capacity (A h)".into(),
            y_label: "terminal voltage (V)".into(),
            series: discharge,
        },
        CellFigure {
            stem: "cell_surface_temperature_history".into(),
            title: "Cell surface temperature during discharge".into(),
            x_label: "time (s)".into(),
            y_label: "temperature (°C)".into(),
            series: surface,
        },
        CellFigure {
            stem: "cell_temperature_history".into(),
            title: "Mean cell temperature during discharge".into(),
            x_label: "time (s)".into(),
            y_label: "temperature (°C)".into(),
            series: history,
        },
        CellFigure {
            stem: "cell_dod".into(),
            title: "Depth of discharge at cut-off".into(),
            x_label: deg.clone(),
            y_label: "DoD (%)".into(),
            series: dod,
        },
        CellFigure {
            stem: "cell_temperature".into(),
            title: "Maximum cell temperature (mean and surface)".into(),
            x_label: deg,
            y_label: "temperature (°C)".into(),
            series: temp,
        },
    ]
}

fn range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5f64.max(0.05 * hi.abs())
    };
    Some((lo - pad, hi + pad))
}

fn draw_on<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    f: &CellFigure,
) -> std::result::Result<(), String> {
    let pts = || f.series.iter().flat_map(|s| s.points.iter());
    let (Some(xr), Some(yr)) = (range(pts().map(|p| p.0)), range(pts().map(|p| p.1))) else {
        return Ok(());
    };
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&area)
        .caption(&f.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&f.x_label)
        .y_desc(&f.y_label)
        .label_style((FONT, 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, s) in f.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let style = ShapeStyle::from(color).stroke_width(2);
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), style))
            .map_err(|e| e.to_string())?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        if s.markers {
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

/// Draw the figures of [`cell_figures`] into `dir` as `<stem>.png` and `<stem>.svg`;
/// returns the files written (figures without data are skipped).
pub fn draw_cell_figures(runs: &[CellRun], dir: &Path) -> Result<Vec<PathBuf>> {
    register_fonts();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut out = Vec::new();
    for f in cell_figures(runs) {
        if f.series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        let png = dir.join(format!("{}.png", f.stem));
        let svg = dir.join(format!("{}.svg", f.stem));
        let fail = |p: &Path, e: String| {
            Error::stage("collect", format!("cannot draw {}: {e}", p.display()))
        };
        draw_on(BitMapBackend::new(&png, (900, 600)).into_drawing_area(), &f)
            .map_err(|e| fail(&png, e))?;
        draw_on(SVGBackend::new(&svg, (900, 600)).into_drawing_area(), &f)
            .map_err(|e| fail(&svg, e))?;
        out.push(png);
        out.push(svg);
    }
    Ok(out)
}
