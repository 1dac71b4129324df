//! The study report's figures (`STUDYDIR/report/`, PNG + SVG, and a CSV behind each),
//! like the seed's Figs. 10–15, with error bars: the 95 % Student-t interval of the
//! mean over realisations (no bar where a case has one realisation).
//!
//! - `porosity`: porosity vs degree, every case on one plot (Fig. 10);
//! - `inclination`: mean ellipsoid inclination vs degree (Fig. 11), cases with rigid bodies;
//! - `permeability-<case>`, `tortuosity-<case>`: K_ii and streamline τ_ii per direction vs
//!   degree for each ellipsoid case (Figs. 12, 14);
//! - `tortuosity-vs-porosity`, `permeability-vs-porosity`: through-plane (zz) τ and K
//!   against porosity for every sphere case (Figs. 13, 15).
//!
//! Input: the summary rows of the study (`crate::study::aggregate`), by property name, so
//! the figures follow the columns of `results.csv`.

use crate::figure::{register_fonts, FONT};
use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One point with its 95 % half-widths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyPoint {
    pub x: f64,
    pub x_half: Option<f64>,
    pub y: f64,
    pub y_half: Option<f64>,
    /// Realisations behind the y value.
    pub n: usize,
}

/// One line.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySeries {
    pub label: String,
    pub points: Vec<StudyPoint>,
}

/// One figure.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFigure {
    pub stem: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_y: bool,
    pub series: Vec<StudySeries>,
}

/// Mean and 95 % half-width of `property` of `case` at each degree: (degree, mean, half, n).
pub type PropertyAt<'a> = &'a dyn Fn(&str, &str) -> Vec<(f64, f64, Option<f64>, usize)>;

fn degree_series(label: &str, pts: Vec<(f64, f64, Option<f64>, usize)>) -> StudySeries {
    StudySeries {
        label: label.into(),
        points: pts
            .into_iter()
            .map(|(x, y, h, n)| StudyPoint {
                x,
                x_half: None,
                y,
                y_half: h,
                n,
            })
            .collect(),
    }
}

/// The figures of a study: `cases` with `true` for ellipsoids (bodies), `at` its summaries.
pub fn study_figures(cases: &[(String, bool)], at: PropertyAt<'_>) -> Vec<StudyFigure> {
    let mut figs = Vec::new();
    let by_degree =
        |stem: &str, title: &str, y: &str, prop: &str, which: &dyn Fn(bool) -> bool| StudyFigure {
            stem: stem.into(),
            title: title.into(),
            x_label: "calendering degree (%)".into(),
            y_label: y.into(),
            log_y: false,
            series: cases
                .iter()
                .filter(|(_, e)| which(*e))
                .map(|(c, _)| degree_series(c, at(c, prop)))
                .filter(|s| !s.points.is_empty())
                .collect(),
        };
    figs.push(by_degree(
        "porosity",
        "Porosity vs calendering degree",
        "porosity ε (–)",
        "porosity",
        &|_| true,
    ));
    figs.push(by_degree(
        "inclination",
        "Mean ellipsoid inclination vs degree",
        "inclination (°)",
        "inclination_deg_mean",
        &|e| e,
    ));
    for (c, ellipsoid) in cases {
        if !ellipsoid {
            continue;
        }
        for (stem, title, y, prefix, suffix, log_y) in [
            (
                "permeability",
                "permeability",
                "K (m²)",
                "permeability_",
                "_m2",
                true,
            ),
            (
                "tortuosity",
                "streamline tortuosity",
                "τ (–)",
                "tortuosity_streamline_",
                "",
                false,
            ),
        ] {
            figs.push(StudyFigure {
                stem: format!("{stem}-{c}"),
                title: format!("{c}: {title} per direction"),
                x_label: "calendering degree (%)".into(),
                y_label: y.into(),
                log_y,
                series: ["xx", "yy", "zz"]
                    .iter()
                    .map(|d| degree_series(d, at(c, &format!("{prefix}{d}{suffix}"))))
                    .filter(|s| !s.points.is_empty())
                    .collect(),
            });
        }
    }
    for (stem, title, y, prop, log_y) in [
        (
            "tortuosity-vs-porosity",
            "Through-plane streamline tortuosity vs porosity (spheres)",
            "τ_zz (–)",
            "tortuosity_streamline_zz",
            false,
        ),
        (
            "permeability-vs-porosity",
            "Through-plane permeability vs porosity (spheres)",
            "K_zz (m²)",
            "permeability_zz_m2",
            true,
        ),
    ] {
        let series = cases
            .iter()
            .filter(|(_, e)| !e)
            .map(|(c, _)| {
                let eps = at(c, "porosity");
                let ys = at(c, prop);
                StudySeries {
                    label: c.clone(),
                    points: ys
                        .iter()
                        .filter_map(|(d, y, yh, n)| {
                            eps.iter().find(|e| e.0 == *d).map(|e| StudyPoint {
                                x: e.1,
                                x_half: e.2,
                                y: *y,
                                y_half: *yh,
                                n: *n,
                            })
                        })
                        .collect(),
                }
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        figs.push(StudyFigure {
            stem: stem.into(),
            title: title.into(),
            x_label: "porosity ε (–)".into(),
            y_label: y.into(),
            log_y,
            series,
        });
    }
    figs.retain(|f| !f.series.is_empty());
    figs
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// The CSV behind a figure: one row per point.
pub fn figure_csv(f: &StudyFigure) -> String {
    let mut s = String::from("series,x,x_ci95_half,y,y_ci95_half,n\n");
    for series in &f.series {
        for p in &series.points {
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                series.label,
                p.x,
                opt(p.x_half),
                p.y,
                opt(p.y_half),
                p.n
            ));
        }
    }
    s
}

/// Draw every figure into `dir` as PNG, SVG and CSV; returns the paths.
pub fn draw_study_figures(figs: &[StudyFigure], dir: &Path) -> Result<Vec<PathBuf>> {
    register_fonts();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut out = Vec::new();
    for f in figs {
        let err = |p: &Path, e: String| {
            Error::io(
                p,
                std::io::Error::other(format!("cannot draw the figure: {e}")),
            )
        };
        let png = dir.join(format!("{}.png", f.stem));
        draw(f, BitMapBackend::new(&png, (900, 600)).into_drawing_area())
            .map_err(|e| err(&png, e))?;
        let svg = dir.join(format!("{}.svg", f.stem));
        draw(f, SVGBackend::new(&svg, (900, 600)).into_drawing_area()).map_err(|e| err(&svg, e))?;
        let csv = dir.join(format!("{}.csv", f.stem));
        std::fs::write(&csv, figure_csv(f)).map_err(|e| Error::io(&csv, e))?;
        out.extend([png, svg, csv]);
    }
    Ok(out)
}

fn colour(i: usize) -> RGBColor {
    // Okabe–Ito (colour-blind safe), then plotters' palette.
    const C: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 0, 0),
    ];
    C.get(i).copied().unwrap_or_else(|| {
        let c = Palette99::pick(i).to_rgba();
        RGBColor(c.0, c.1, c.2)
    })
}

fn range(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        let m = 0.06 * (hi - lo);
        (lo - m, hi + m)
    } else {
        let w = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - w, hi + w)
    }
}

macro_rules! draw_study_chart {
    ($root:expr, $f:expr, $xr:expr, $yr:expr, $yfmt:expr, $ylo:expr) => {{
        let f = $f;
        let mut chart = ChartBuilder::on(&$root)
            .caption(&f.title, (FONT, 22))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d($xr, $yr)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(f.x_label.as_str())
            .y_desc(f.y_label.as_str())
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .y_label_formatter($yfmt)
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, s) in f.series.iter().enumerate() {
            let c = colour(i);
            let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.x, p.y)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
                .map_err(|e| e.to_string())?;
            // Error bars as plain segments (plotters' ErrorBar needs a feature this crate
            // does not enable): the 95 % interval of y, and of x where it is a mean too.
            let bars = s.points.iter().filter_map(|p| {
                p.y_half.map(|h| {
                    PathElement::new(
                        vec![(p.x, ($ylo)(p.y - h, p.y)), (p.x, p.y + h)],
                        c.stroke_width(1),
                    )
                })
            });
            chart.draw_series(bars).map_err(|e| e.to_string())?;
            let xbars = s.points.iter().filter_map(|p| {
                p.x_half.map(|h| {
                    PathElement::new(vec![(p.x - h, p.y), (p.x + h, p.y)], c.stroke_width(1))
                })
            });
            chart.draw_series(xbars).map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }};
}

/// Render one figure (PNG or SVG backend).
pub fn draw<DB: DrawingBackend>(
    f: &StudyFigure,
    root: DrawingArea<DB, Shift>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let pts: Vec<&StudyPoint> = f
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.x.is_finite() && p.y.is_finite() && (!f.log_y || p.y > 0.0))
        .collect();
    if pts.is_empty() {
        return Err("no data to draw".into());
    }
    let fold = |g: &dyn Fn(&StudyPoint) -> f64, min: bool| {
        pts.iter().map(|p| g(p)).fold(
            if min {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            |a, b| if min { a.min(b) } else { a.max(b) },
        )
    };
    let (x0, x1) = range(
        fold(&|p| p.x - p.x_half.unwrap_or(0.0), true),
        fold(&|p| p.x + p.x_half.unwrap_or(0.0), false),
    );
    let yhi = fold(&|p| p.y + p.y_half.unwrap_or(0.0), false);
    if f.log_y {
        // Bars reaching below zero are cut at a thousandth of the value on a log axis.
        let ylo = fold(&|p| (p.y - p.y_half.unwrap_or(0.0)).max(p.y * 1e-3), true);
        let l = ylo.log10().floor();
        let h = yhi.log10().ceil().max(l + 1.0);
        let yr = (10f64.powf(l - 0.02)..10f64.powf(h + 0.02)).log_scale();
        draw_study_chart!(
            root,
            f,
            x0..x1,
            yr,
            &|v: &f64| format!("{v:.0e}"),
            |lo: f64, y: f64| lo.max(y * 1e-3)
        );
    } else {
        let ylo = fold(&|p| p.y - p.y_half.unwrap_or(0.0), true);
        let (y0, y1) = range(ylo, yhi);
        let decimals = (1.0 - ((y1 - y0) / 10.0).log10().floor()).clamp(0.0, 8.0) as usize;
        draw_study_chart!(
            root,
            f,
            x0..x1,
            y0..y1,
            &|v: &f64| format!("{v:.decimals$}"),
            |lo: f64, _y: f64| lo
        );
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_follow_the_case_shapes_and_carry_intervals() {
        let cases = vec![("s".to_string(), false), ("e".to_string(), true)];
        let at = |c: &str, p: &str| -> Vec<(f64, f64, Option<f64>, usize)> {
            match (c, p) {
                (_, "porosity") => vec![(0.0, 0.45, Some(0.01), 3), (30.0, 0.3, Some(0.02), 3)],
                ("e", "permeability_zz_m2") => vec![(0.0, 1e-13, Some(2e-14), 3)],
                ("s", "tortuosity_streamline_zz") => vec![(0.0, 1.2, None, 1)],
                _ => Vec::new(),
            }
        };
        let figs = study_figures(&cases, &at);
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(
            stems,
            ["porosity", "permeability-e", "tortuosity-vs-porosity"]
        );
        assert_eq!(figs[0].series.len(), 2);
        let tvp = &figs[2].series[0].points[0];
        assert_eq!(
            (tvp.x, tvp.x_half, tvp.y, tvp.y_half),
            (0.45, Some(0.01), 1.2, None)
        );
        let csv = figure_csv(&figs[0]);
        assert!(
            csv.starts_with("series,x,x_ci95_half,y,y_ci95_half,n\ns,0,,0.45,0.01,3\n"),
            "{csv}"
        );
        let tmp = tempfile::tempdir().unwrap();
        let paths = draw_study_figures(&figs, tmp.path()).unwrap();
        assert_eq!(paths.len(), 9);
        assert!(paths
            .iter()
            .all(|p| std::fs::metadata(p).unwrap().len() > 0));
    }
}
