//! The planar porosity profile along z of every degree: `porosity_profile.csv` and a figure,
//! so users see the loose layers at the plates that the bulk region leaves out.
//!
//! One CSV row per case, degree and voxel layer: the layer's mid-height above the bottom
//! plate, its pore fraction, and whether it belongs to the bulk region (`pore.json`).

use super::rundir::RunData;
use crate::figure::{Axis, Figure, Panel, Series};
use crate::{Error, Result};
use std::path::Path;

/// Write `porosity_profile.csv` for `runs` into `path`; false when no run has a profile.
pub fn write_profile_csv(runs: &[RunData], path: &Path) -> Result<bool> {
    let mut w = csv::Writer::from_path(path).map_err(|e| Error::input(path, e.to_string()))?;
    let csv_err = |e: csv::Error| Error::input(path, e.to_string());
    w.write_record(["case", "degree_pct", "z_m", "porosity", "in_bulk"])
        .map_err(csv_err)?;
    let mut any = false;
    for run in runs {
        for d in &run.degrees {
            let Some(ps) = &d.pore else { continue };
            let bulk = ps.bulk.as_ref().map(|b| b.layers());
            for (k, eps) in ps.porosity_profile.iter().enumerate() {
                any = true;
                let z = (k as f64 + 0.5) * ps.voxel_size_m;
                let in_bulk = bulk.as_ref().is_some_and(|b| b.contains(&k));
                w.write_record([
                    run.case_name.clone(),
                    format!("{}", d.degree_pct),
                    format!("{z:e}"),
                    format!("{eps}"),
                    format!("{in_bulk}"),
                ])
                .map_err(csv_err)?;
            }
        }
    }
    w.flush().map_err(|e| Error::io(path, e))?;
    Ok(any)
}

/// The profile figure: planar porosity against height above the bottom plate, one line per
/// degree (and case, when several).
pub fn profile_figure(runs: &[RunData]) -> Option<Figure> {
    let multi = runs.len() > 1;
    let mut series = Vec::new();
    for run in runs {
        for d in &run.degrees {
            let Some(ps) = &d.pore else { continue };
            if ps.porosity_profile.is_empty() {
                continue;
            }
            let label = if multi {
                format!("{} {} %", run.case_name, d.degree_pct)
            } else {
                format!("{} %", d.degree_pct)
            };
            let points: Vec<(f64, f64)> = ps
                .porosity_profile
                .iter()
                .enumerate()
                .map(|(k, eps)| ((k as f64 + 0.5) * ps.voxel_size_m * 1e6, *eps))
                .collect();
            series.push(Series::line(label, points));
        }
    }
    let mut panel = Panel::new(
        "",
        Axis::linear("height above the bottom plate (µm)"),
        Axis::linear("planar porosity (–)"),
    );
    panel.series = series;
    let fig = Figure::single("porosity_profile", panel).prune();
    fig.has_data().then_some(fig)
}
