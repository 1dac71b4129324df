//! `results/cell.csv`: one row per cell-model result.

use crate::model::CellResult;
use crate::{Error, Result};
use std::path::Path;

/// The CSV header (pinned columns first, more may follow).
pub const COLUMNS: &[&str] = &[
    "degree",
    "capacity_ah",
    "dod",
    "energy_wh",
    "t_mean_max_c",
    "t_max_c",
    "engine",
    "model",
    "parameter_set",
    "current_a",
    "termination",
    "porosity",
    "tortuosity_electrolyte",
    "thickness_m",
    "active_fraction",
    "particle_radius_m",
    "t_surface_max_c",
    "nominal_capacity_ah",
    "cell_format",
    "heat_transfer_w_m2_k",
    "biot",
];

/// Write `results` (one row each, in the given order) to `path`.
pub fn write_cell_csv(results: &[CellResult], path: &Path) -> Result<()> {
    let io = |e: csv::Error| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record(COLUMNS).map_err(io)?;
    for r in results {
        let c = &r.cathode;
        let th = r.thermal.as_ref();
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        w.write_record([
            r.degree_pct.to_string(),
            r.capacity_ah.to_string(),
            r.dod.to_string(),
            r.energy_wh.to_string(),
            r.t_mean_max_c.to_string(),
            r.t_max_c.to_string(),
            r.engine.clone(),
            r.model.clone(),
            r.parameter_set.clone(),
            r.current_a.to_string(),
            r.termination.clone(),
            c.porosity.to_string(),
            c.tortuosity_electrolyte.to_string(),
            c.thickness_m.to_string(),
            c.active_fraction.to_string(),
            c.particle_radius_m.to_string(),
            opt(r.t_surface_max_c),
            r.nominal_capacity_ah.to_string(),
            th.map(|t| t.format.clone()).unwrap_or_default(),
            opt(th.map(|t| t.heat_transfer_w_m2_k)),
            opt(th.map(|t| t.biot)),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(path, e))?;
    Ok(())
}
