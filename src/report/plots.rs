//! The figures `calsim collect` draws, in the house style of [`crate::figure`]
//! (PNG 1800 px wide and SVG), matching the seed's:
//!
//! - `porosity`: porosity ε vs calendering degree (seed Fig. 10, eq. 20);
//! - `tortuosity_streamline`: τ_xx, τ_yy, τ_zz vs degree (Figs. 11–12, eq. 21);
//! - `tortuosity_factor`: diffusive tortuosity factor τ_f per direction vs degree;
//! - `permeability`: K_xx, K_yy, K_zz vs degree, log y (Fig. 14, eq. 22);
//! - `tortuosity_vs_porosity`, `permeability_vs_porosity`: τ and K against ε
//!   (Figs. 13 and 15);
//! - `inclination`: mean ellipsoid inclination vs degree, only when the packings
//!   have rigid bodies;
//! - `top_pressure`: top-plate pressure vs compressive strain (the compaction
//!   curve the seed calibrates against in Fig. 2).
//!
//! One run: the three directions share one frame, the legend names them.
//! Several runs: one panel per direction (like the seed's Figs. 12 and 14) with one
//! colour per run, the legend naming the cases; porosity, inclination and pressure
//! stay one frame. The cell-model figures (Figs. 16–17) are
//! `crate::cell::draw_cell_figures`. A figure with no data is not drawn.

use super::results::ResultRow;
use super::rundir::RunData;
use crate::figure::{self, Axis as FigAxis, Figure, Panel, Series};
use crate::model::Axis;
use crate::Result;
use std::path::{Path, PathBuf};

/// A run's rows and pressure history, as the figures need them.
pub struct PlotRun<'a> {
    pub case: &'a str,
    pub rows: Vec<&'a ResultRow>,
    pub run: &'a RunData,
}

/// The calendering-degree axis every degree figure shares.
pub fn degree_axis() -> FigAxis {
    FigAxis::linear("calendering degree (%)")
}

/// The legend entry of a direction.
pub fn direction_label(axis: Axis) -> String {
    format!("along {}", axis.name())
}

/// A per-direction column of a row.
type Column<'a> = &'a dyn Fn(&ResultRow, Axis) -> Option<f64>;
/// A scalar column of a row.
type Scalar<'a> = &'a dyn Fn(&ResultRow) -> Option<f64>;

/// One figure of a per-direction quantity: one frame with a series per direction for
/// a single run, one panel per direction with a series per run for several.
fn per_direction(
    stem: &str,
    runs: &[PlotRun<'_>],
    x: (&FigAxis, Scalar<'_>),
    y: (FigAxis, Column<'_>),
) -> Figure {
    let points = |rows: &[&ResultRow], axis: Axis| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| Some(((x.1)(r)?, (y.1)(r, axis)?)))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    if runs.len() == 1 {
        let mut p = Panel::new("", x.0.clone(), y.0);
        for axis in Axis::ALL {
            p.series.push(Series::markers(
                direction_label(axis),
                points(&runs[0].rows, axis),
            ));
        }
        return Figure::single(stem, p).prune();
    }
    let panels = Axis::ALL
        .iter()
        .map(|&axis| {
            let mut p = Panel::new(direction_label(axis), x.0.clone(), y.0.clone());
            for pr in runs {
                p.series
                    .push(Series::markers(pr.case, points(&pr.rows, axis)));
            }
            p
        })
        .collect();
    Figure {
        stem: stem.into(),
        panels,
        columns: 3,
        share_y: true,
    }
    .prune()
}

/// One frame of a scalar per degree, one series per run.
fn per_run(
    stem: &str,
    runs: &[PlotRun<'_>],
    y: FigAxis,
    f: Scalar<'_>,
    single_label: &str,
) -> Figure {
    let mut p = Panel::new("", degree_axis(), y);
    for pr in runs {
        let label = if runs.len() == 1 {
            single_label
        } else {
            pr.case
        };
        p.series.push(Series::markers(
            label,
            pr.rows
                .iter()
                .filter_map(|r| f(r).map(|v| (r.degree_pct, v))),
        ));
    }
    Figure::single(stem, p).prune()
}

/// The figures for `runs` (data only; [`draw_all`] renders them).
pub fn figures(runs: &[PlotRun<'_>]) -> Vec<Figure> {
    let degree = |r: &ResultRow| Some(r.degree_pct);
    let porosity = |r: &ResultRow| r.porosity;
    let deg_axis = degree_axis();
    let eps_axis = FigAxis::linear("porosity ε (–)");
    let tau_axis = || FigAxis::linear("streamline tortuosity τ (–)");
    let k_axis = || FigAxis::log("permeability K (m²)");
    let tau = |r: &ResultRow, a: Axis| r.tortuosity_streamline(a);
    let factor = |r: &ResultRow, a: Axis| r.tortuosity_factor(a);
    let perm = |r: &ResultRow, a: Axis| r.permeability(a);

    let mut pressure = Panel::new(
        "",
        FigAxis::linear("compressive strain (%)"),
        FigAxis::linear("top-plate pressure (MPa)"),
    );
    for pr in runs {
        let label = if runs.len() == 1 {
            "top plate"
        } else {
            pr.case
        };
        pressure.series.push(Series::line(
            label,
            pr.run
                .pressure
                .iter()
                .map(|p| (100.0 * p.strain, p.top_pressure_pa * 1e-6)),
        ));
    }

    let out = vec![
        per_run("porosity", runs, eps_axis.clone(), &porosity, "ε"),
        per_direction(
            "tortuosity_streamline",
            runs,
            (&deg_axis, &degree),
            (tau_axis(), &tau),
        ),
        per_direction(
            "tortuosity_factor",
            runs,
            (&deg_axis, &degree),
            (
                FigAxis::linear("diffusive tortuosity factor τ_f (–)"),
                &factor,
            ),
        ),
        per_direction(
            "permeability",
            runs,
            (&deg_axis, &degree),
            (k_axis(), &perm),
        ),
        per_direction(
            "tortuosity_vs_porosity",
            runs,
            (&eps_axis, &porosity),
            (tau_axis(), &tau),
        ),
        per_direction(
            "permeability_vs_porosity",
            runs,
            (&eps_axis, &porosity),
            (k_axis(), &perm),
        ),
        per_run(
            "inclination",
            runs,
            FigAxis::linear("mean inclination to the xy plane (°)"),
            &|r: &ResultRow| r.inclination_deg_mean,
            "inclination",
        ),
        Figure::single("top_pressure", pressure).prune(),
    ];
    out.into_iter().filter(Figure::has_data).collect()
}

/// Draw every figure as `<dir>/<stem>.png` and `<dir>/<stem>.svg`; returns the paths.
pub fn draw_all(figures: &[Figure], dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for f in figures {
        out.extend(figure::draw(f, dir)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(case: &str, d: f64, eps: f64, k: f64) -> ResultRow {
        ResultRow {
            case: case.into(),
            degree_pct: d,
            porosity: Some(eps),
            permeability_xx_m2: Some(k),
            permeability_zz_m2: Some(0.0),
            tortuosity_streamline_xx: Some(1.1),
            ..ResultRow::default()
        }
    }

    #[test]
    fn one_run_shares_a_frame_and_several_get_a_panel_per_direction() {
        let run = RunData::default();
        let a = [row("a", 0.0, 0.45, 1e-12), row("a", 10.0, 0.40, 5e-13)];
        let b = [row("b", 0.0, 0.46, 2e-12)];
        let one = figures(&[PlotRun {
            case: "a",
            rows: a.iter().collect(),
            run: &run,
        }]);
        let perm = one.iter().find(|f| f.stem == "permeability").unwrap();
        assert_eq!(perm.panels.len(), 1);
        // K_zz = 0 cannot be drawn on a log axis: only x is left, so no legend.
        assert_eq!(perm.labels(), ["along x"]);
        let por = one.iter().find(|f| f.stem == "porosity").unwrap();
        assert_eq!(por.labels(), ["ε"]);
        assert!(one.iter().any(|f| f.stem == "permeability_vs_porosity"));
        assert!(!one.iter().any(|f| f.stem == "top_pressure"));

        let two = figures(&[
            PlotRun {
                case: "a",
                rows: a.iter().collect(),
                run: &run,
            },
            PlotRun {
                case: "b",
                rows: b.iter().collect(),
                run: &run,
            },
        ]);
        let perm = two.iter().find(|f| f.stem == "permeability").unwrap();
        assert_eq!(perm.panels.len(), 1, "only x has data");
        assert_eq!(perm.panels[0].title, "along x");
        assert_eq!(perm.labels(), ["a", "b"]);
        assert!(perm.share_y);
    }
}
