//! The cell-model figures (seed Figs. 16–17), drawn in the house style of
//! [`crate::figure`] (PNG 1800 px wide and SVG):
//!
//! - `cell_discharge`: terminal voltage vs discharged capacity, one line per degree;
//! - `cell_discharge_dod`: terminal voltage vs depth of discharge, one line per degree (Fig. 16c);
//! - `cell_surface_temperature_history`: pouch surface temperature vs time per degree (Fig. 16a);
//! - `cell_temperature_history`: mean cell temperature vs time per degree (Fig. 16b);
//! - `cell_dod`: depth of discharge at cut-off vs degree (Fig. 17b);
//! - `cell_temperature`: maximum mean and surface temperature vs degree (Fig. 17a).
//!
//! Several runs (e.g. particle sizes): the curves get one panel per run (the degrees
//! keep their colours across panels); the per-degree figures overlay the runs in one
//! frame, one colour per run.

use crate::figure::{self, Axis, Figure, Panel, Series};
use crate::model::CellResult;
use crate::Result;
use std::path::{Path, PathBuf};

/// One labelled set of results (one case / particle size), one result per degree.
#[derive(Debug, Clone)]
pub struct CellRun {
    pub label: String,
    pub results: Vec<CellResult>,
}

/// Legend entry of a degree's curve.
fn degree_label(d: f64) -> String {
    format!("{d} %")
}

/// A curve figure: one line per degree, one panel per run when there are several.
fn curves(
    stem: &str,
    runs: &[CellRun],
    x: Axis,
    y: Axis,
    f: &dyn Fn(&CellResult) -> Vec<(f64, f64)>,
) -> Figure {
    let panels = runs
        .iter()
        .map(|run| {
            let title = if runs.len() > 1 {
                run.label.clone()
            } else {
                String::new()
            };
            let mut p = Panel::new(title, x.clone(), y.clone());
            for r in &run.results {
                p.series
                    .push(Series::line(degree_label(r.degree_pct), f(r)));
            }
            p
        })
        .collect();
    Figure {
        stem: stem.into(),
        panels,
        columns: 0,
        share_y: true,
    }
    .prune()
}

/// A per-degree figure: one frame, one series per run.
fn per_degree(stem: &str, runs: &[CellRun], y: Axis, f: &dyn Fn(&CellResult) -> f64) -> Figure {
    let mut p = Panel::new("", Axis::linear("calendering degree (%)"), y);
    for run in runs {
        let label = if runs.len() > 1 {
            run.label.clone()
        } else {
            run.results
                .first()
                .map(|r| format!("{} {}", r.engine, r.model))
                .unwrap_or_default()
        };
        p.series.push(Series::markers(
            label,
            run.results.iter().map(|r| (r.degree_pct, f(r))),
        ));
    }
    Figure::single(stem, p).prune()
}

/// Maximum mean and (two-node pouch) surface temperature vs degree: one series of each
/// per run.
fn cell_temperature(runs: &[CellRun]) -> Figure {
    let mut p = Panel::new(
        "",
        Axis::linear("calendering degree (%)"),
        Axis::linear("maximum cell temperature (°C)"),
    );
    for run in runs {
        let name = if runs.len() > 1 {
            format!("{} ", run.label)
        } else {
            String::new()
        };
        p.series.push(Series::markers(
            format!("{name}mean"),
            run.results.iter().map(|r| (r.degree_pct, r.t_mean_max_c)),
        ));
        p.series.push(Series::markers(
            format!("{name}surface"),
            run.results
                .iter()
                .filter_map(|r| r.t_surface_max_c.map(|t| (r.degree_pct, t))),
        ));
    }
    Figure::single("cell_temperature", p).prune()
}

/// The figures' data for `runs` (figures without data are left out).
pub fn cell_figures(runs: &[CellRun]) -> Vec<Figure> {
    let volt = || Axis::linear("terminal voltage (V)");
    let zip = |a: &[f64], b: &[f64], k: f64| -> Vec<(f64, f64)> {
        a.iter().zip(b).map(|(x, y)| (k * x, *y)).collect()
    };
    let figs = vec![
        curves(
            "cell_discharge",
            runs,
            Axis::linear("discharged capacity (A h)"),
            volt(),
            &|r| zip(&r.discharged_ah, &r.voltage_v, 1.0),
        ),
        curves(
            "cell_discharge_dod",
            runs,
            Axis::linear("depth of discharge (%)"),
            volt(),
            &|r| {
                let k = if r.nominal_capacity_ah > 0.0 {
                    100.0 / r.nominal_capacity_ah
                } else {
                    f64::NAN
                };
                zip(&r.discharged_ah, &r.voltage_v, k)
            },
        ),
        curves(
            "cell_surface_temperature_history",
            runs,
            Axis::linear("time (s)"),
            Axis::linear("cell surface temperature (°C)"),
            &|r| {
                if r.surface_temperature_c.len() == r.time_s.len() {
                    zip(&r.time_s, &r.surface_temperature_c, 1.0)
                } else {
                    Vec::new()
                }
            },
        ),
        curves(
            "cell_temperature_history",
            runs,
            Axis::linear("time (s)"),
            Axis::linear("mean cell temperature (°C)"),
            &|r| zip(&r.time_s, &r.temperature_c, 1.0),
        ),
        per_degree(
            "cell_dod",
            runs,
            Axis::linear("depth of discharge at cut-off (%)"),
            &|r| 100.0 * r.dod,
        ),
        cell_temperature(runs),
    ];
    figs.into_iter().filter(Figure::has_data).collect()
}

/// Draw the figures of [`cell_figures`] into `dir` as `<stem>.png` and `<stem>.svg`;
/// returns the files written (figures without data are skipped).
pub fn draw_cell_figures(runs: &[CellRun], dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for f in cell_figures(runs) {
        out.extend(figure::draw(&f, dir)?);
    }
    Ok(out)
}
