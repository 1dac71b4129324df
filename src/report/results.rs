//! The results table: one [`ResultRow`] per run and calendering degree, and the
//! three files `calsim collect` writes from it: `results.csv` (the pinned
//! columns of DESIGN.md, in order, blank = not computed, extras after),
//! `results.json` (the rows plus provenance) and `summary.md`.
//!
//! Columns and their sources (run-directory files, see `docs/report.md`):
//! porosities and bed height from `pore/<deg>/pore.json` (seed eq. 20);
//! permeability, tortuosities and connected porosity from
//! `flow/<deg>/<dir>/transport.json` (eq. 21, 22); top pressure and
//! inclination from `dem/packing-<deg>.json`. The extra columns
//! `effective_transport_streamline_ii = ε / τ_ii` are the seed's eq. 23–24
//! ratio (κ_eff/κ = D_eff/D) with the streamline tortuosity the seed uses,
//! `effective_transport_factor_ii = ε / τ_f,ii` the same with the diffusive
//! tortuosity factor (TauFactor/PyBaMM sense); ε is the geometric porosity.
//! The `cell_*` columns come from `cell/<deg>/cell.json` (`model::CellResult`).

use super::rundir::RunData;
use crate::model::stage_record::Manifest;
use crate::model::Axis;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The pinned columns of `results.csv`, in order (DESIGN.md).
pub const PINNED_COLUMNS: [&str; 24] = [
    "case",
    "degree_pct",
    "dem_engine",
    "flow_engine",
    "bed_height_m",
    "top_pressure_pa",
    "porosity",
    "porosity_voxel",
    "connected_porosity_x",
    "connected_porosity_y",
    "connected_porosity_z",
    "permeability_xx_m2",
    "permeability_yy_m2",
    "permeability_zz_m2",
    "tortuosity_streamline_xx",
    "tortuosity_streamline_yy",
    "tortuosity_streamline_zz",
    "tortuosity_hydraulic_xx",
    "tortuosity_hydraulic_yy",
    "tortuosity_hydraulic_zz",
    "tortuosity_factor_xx",
    "tortuosity_factor_yy",
    "tortuosity_factor_zz",
    "inclination_deg_mean",
];

/// One row of `results.csv`: a run at one calendering degree (SI units).
///
/// Field order is the column order; the first 24 fields are [`PINNED_COLUMNS`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub case: String,
    pub degree_pct: f64,
    pub dem_engine: Option<String>,
    pub flow_engine: Option<String>,
    pub bed_height_m: Option<f64>,
    pub top_pressure_pa: Option<f64>,
    pub porosity: Option<f64>,
    pub porosity_voxel: Option<f64>,
    pub connected_porosity_x: Option<f64>,
    pub connected_porosity_y: Option<f64>,
    pub connected_porosity_z: Option<f64>,
    pub permeability_xx_m2: Option<f64>,
    pub permeability_yy_m2: Option<f64>,
    pub permeability_zz_m2: Option<f64>,
    pub tortuosity_streamline_xx: Option<f64>,
    pub tortuosity_streamline_yy: Option<f64>,
    pub tortuosity_streamline_zz: Option<f64>,
    pub tortuosity_hydraulic_xx: Option<f64>,
    pub tortuosity_hydraulic_yy: Option<f64>,
    pub tortuosity_hydraulic_zz: Option<f64>,
    pub tortuosity_factor_xx: Option<f64>,
    pub tortuosity_factor_yy: Option<f64>,
    pub tortuosity_factor_zz: Option<f64>,
    pub inclination_deg_mean: Option<f64>,
    // ---- extras (not pinned) ----
    /// ε / τ_streamline (seed eq. 23–24 with the seed's τ).
    pub effective_transport_streamline_xx: Option<f64>,
    pub effective_transport_streamline_yy: Option<f64>,
    pub effective_transport_streamline_zz: Option<f64>,
    /// ε / τ_f (diffusive tortuosity factor).
    pub effective_transport_factor_xx: Option<f64>,
    pub effective_transport_factor_yy: Option<f64>,
    pub effective_transport_factor_zz: Option<f64>,
    /// Top-plate force at the snapshot (N).
    pub top_force_n: Option<f64>,
    /// Binder bonds broken by the snapshot (native DEM only).
    pub bonds_broken: Option<u64>,
    /// Number of spheres and rigid bodies in the packing.
    pub spheres: Option<usize>,
    pub bodies: Option<usize>,
    // ---- bulk region and resolution (docs/bulk.md) ----
    /// Pore fraction of the bulk region (the interior layers the pinned transport columns are
    /// measured in) and its thickness in particle diameters.
    pub porosity_bulk: Option<f64>,
    pub bulk_thickness_diameters: Option<f64>,
    /// Voxel edge (m) and particle diameters (Sauter mean / equal-volume sphere) per voxel⁻¹.
    pub voxel_size_m: Option<f64>,
    pub voxels_per_diameter: Option<f64>,
    /// Estimated relative error of the bulk permeability (companion solve on a grid twice as
    /// coarse, Richardson), the extrapolated value, and whether the error meets the case's
    /// `[flow] target_rel_error`.
    pub permeability_xx_rel_error: Option<f64>,
    pub permeability_yy_rel_error: Option<f64>,
    pub permeability_zz_rel_error: Option<f64>,
    pub permeability_xx_extrapolated_m2: Option<f64>,
    pub permeability_yy_extrapolated_m2: Option<f64>,
    pub permeability_zz_extrapolated_m2: Option<f64>,
    pub resolved_xx: Option<bool>,
    pub resolved_yy: Option<bool>,
    pub resolved_zz: Option<bool>,
    /// Through-plane over in-plane: the bulk z value over the mean of the bulk x and y values
    /// (1 for an isotropic bed; docs/bulk.md, "Isotropy").
    pub permeability_zz_over_xy: Option<f64>,
    pub tortuosity_streamline_zz_over_xy: Option<f64>,
    pub tortuosity_hydraulic_zz_over_xy: Option<f64>,
    pub tortuosity_factor_zz_over_xy: Option<f64>,
    // ---- as confined between the plates: the whole bed, plates as walls along it,
    // inlet-outlet through it ----
    pub connected_porosity_x_confined: Option<f64>,
    pub connected_porosity_y_confined: Option<f64>,
    pub connected_porosity_z_confined: Option<f64>,
    pub permeability_xx_confined_m2: Option<f64>,
    pub permeability_yy_confined_m2: Option<f64>,
    pub permeability_zz_confined_m2: Option<f64>,
    pub tortuosity_streamline_xx_confined: Option<f64>,
    pub tortuosity_streamline_yy_confined: Option<f64>,
    pub tortuosity_streamline_zz_confined: Option<f64>,
    pub tortuosity_hydraulic_xx_confined: Option<f64>,
    pub tortuosity_hydraulic_yy_confined: Option<f64>,
    pub tortuosity_hydraulic_zz_confined: Option<f64>,
    pub tortuosity_factor_xx_confined: Option<f64>,
    pub tortuosity_factor_yy_confined: Option<f64>,
    pub tortuosity_factor_zz_confined: Option<f64>,
    /// Why bulk columns are blank (a bulk region too thin for a number, ...).
    pub bulk_note: Option<String>,
    /// Cell model at this degree (`cell/<deg>/cell.json`): engine, discharged
    /// capacity (A h), depth of discharge, energy (W h), peak temperature (°C).
    pub cell_engine: Option<String>,
    pub cell_capacity_ah: Option<f64>,
    pub cell_dod: Option<f64>,
    pub cell_energy_wh: Option<f64>,
    pub cell_t_max_c: Option<f64>,
}

/// The per-direction columns of one row, for one axis.
struct AxisColumns<'a> {
    connected_porosity: &'a mut Option<f64>,
    permeability: &'a mut Option<f64>,
    streamline: &'a mut Option<f64>,
    hydraulic: &'a mut Option<f64>,
    factor: &'a mut Option<f64>,
    effective_streamline: &'a mut Option<f64>,
    effective_factor: &'a mut Option<f64>,
    rel_error: &'a mut Option<f64>,
    extrapolated: &'a mut Option<f64>,
    resolved: &'a mut Option<bool>,
    connected_porosity_confined: &'a mut Option<f64>,
    permeability_confined: &'a mut Option<f64>,
    streamline_confined: &'a mut Option<f64>,
    hydraulic_confined: &'a mut Option<f64>,
    factor_confined: &'a mut Option<f64>,
}

impl ResultRow {
    fn axis_columns(&mut self, axis: Axis) -> AxisColumns<'_> {
        match axis {
            Axis::X => AxisColumns {
                connected_porosity: &mut self.connected_porosity_x,
                permeability: &mut self.permeability_xx_m2,
                streamline: &mut self.tortuosity_streamline_xx,
                hydraulic: &mut self.tortuosity_hydraulic_xx,
                factor: &mut self.tortuosity_factor_xx,
                effective_streamline: &mut self.effective_transport_streamline_xx,
                effective_factor: &mut self.effective_transport_factor_xx,
                rel_error: &mut self.permeability_xx_rel_error,
                extrapolated: &mut self.permeability_xx_extrapolated_m2,
                resolved: &mut self.resolved_xx,
                connected_porosity_confined: &mut self.connected_porosity_x_confined,
                permeability_confined: &mut self.permeability_xx_confined_m2,
                streamline_confined: &mut self.tortuosity_streamline_xx_confined,
                hydraulic_confined: &mut self.tortuosity_hydraulic_xx_confined,
                factor_confined: &mut self.tortuosity_factor_xx_confined,
            },
            Axis::Y => AxisColumns {
                connected_porosity: &mut self.connected_porosity_y,
                permeability: &mut self.permeability_yy_m2,
                streamline: &mut self.tortuosity_streamline_yy,
                hydraulic: &mut self.tortuosity_hydraulic_yy,
                factor: &mut self.tortuosity_factor_yy,
                effective_streamline: &mut self.effective_transport_streamline_yy,
                effective_factor: &mut self.effective_transport_factor_yy,
                rel_error: &mut self.permeability_yy_rel_error,
                extrapolated: &mut self.permeability_yy_extrapolated_m2,
                resolved: &mut self.resolved_yy,
                connected_porosity_confined: &mut self.connected_porosity_y_confined,
                permeability_confined: &mut self.permeability_yy_confined_m2,
                streamline_confined: &mut self.tortuosity_streamline_yy_confined,
                hydraulic_confined: &mut self.tortuosity_hydraulic_yy_confined,
                factor_confined: &mut self.tortuosity_factor_yy_confined,
            },
            Axis::Z => AxisColumns {
                connected_porosity: &mut self.connected_porosity_z,
                permeability: &mut self.permeability_zz_m2,
                streamline: &mut self.tortuosity_streamline_zz,
                hydraulic: &mut self.tortuosity_hydraulic_zz,
                factor: &mut self.tortuosity_factor_zz,
                effective_streamline: &mut self.effective_transport_streamline_zz,
                effective_factor: &mut self.effective_transport_factor_zz,
                rel_error: &mut self.permeability_zz_rel_error,
                extrapolated: &mut self.permeability_zz_extrapolated_m2,
                resolved: &mut self.resolved_zz,
                connected_porosity_confined: &mut self.connected_porosity_z_confined,
                permeability_confined: &mut self.permeability_zz_confined_m2,
                streamline_confined: &mut self.tortuosity_streamline_zz_confined,
                hydraulic_confined: &mut self.tortuosity_hydraulic_zz_confined,
                factor_confined: &mut self.tortuosity_factor_zz_confined,
            },
        }
    }

    /// Permeability along `axis`.
    pub fn permeability(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::X => self.permeability_xx_m2,
            Axis::Y => self.permeability_yy_m2,
            Axis::Z => self.permeability_zz_m2,
        }
    }

    /// Streamline tortuosity along `axis`.
    pub fn tortuosity_streamline(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::X => self.tortuosity_streamline_xx,
            Axis::Y => self.tortuosity_streamline_yy,
            Axis::Z => self.tortuosity_streamline_zz,
        }
    }

    /// Hydraulic tortuosity along `axis`.
    pub fn tortuosity_hydraulic(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::X => self.tortuosity_hydraulic_xx,
            Axis::Y => self.tortuosity_hydraulic_yy,
            Axis::Z => self.tortuosity_hydraulic_zz,
        }
    }

    /// Diffusive tortuosity factor along `axis`.
    pub fn tortuosity_factor(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::X => self.tortuosity_factor_xx,
            Axis::Y => self.tortuosity_factor_yy,
            Axis::Z => self.tortuosity_factor_zz,
        }
    }

    /// Connected porosity along `axis`.
    pub fn connected_porosity(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::X => self.connected_porosity_x,
            Axis::Y => self.connected_porosity_y,
            Axis::Z => self.connected_porosity_z,
        }
    }

    /// The numeric columns as (column name, value), in column order; used by
    /// the reproduce comparison.
    pub fn numeric_columns(&self) -> Vec<(&'static str, Option<f64>)> {
        vec![
            ("bed_height_m", self.bed_height_m),
            ("top_pressure_pa", self.top_pressure_pa),
            ("porosity", self.porosity),
            ("porosity_voxel", self.porosity_voxel),
            ("connected_porosity_x", self.connected_porosity_x),
            ("connected_porosity_y", self.connected_porosity_y),
            ("connected_porosity_z", self.connected_porosity_z),
            ("permeability_xx_m2", self.permeability_xx_m2),
            ("permeability_yy_m2", self.permeability_yy_m2),
            ("permeability_zz_m2", self.permeability_zz_m2),
            ("tortuosity_streamline_xx", self.tortuosity_streamline_xx),
            ("tortuosity_streamline_yy", self.tortuosity_streamline_yy),
            ("tortuosity_streamline_zz", self.tortuosity_streamline_zz),
            ("tortuosity_hydraulic_xx", self.tortuosity_hydraulic_xx),
            ("tortuosity_hydraulic_yy", self.tortuosity_hydraulic_yy),
            ("tortuosity_hydraulic_zz", self.tortuosity_hydraulic_zz),
            ("tortuosity_factor_xx", self.tortuosity_factor_xx),
            ("tortuosity_factor_yy", self.tortuosity_factor_yy),
            ("tortuosity_factor_zz", self.tortuosity_factor_zz),
            ("inclination_deg_mean", self.inclination_deg_mean),
            ("top_force_n", self.top_force_n),
            ("porosity_bulk", self.porosity_bulk),
            ("permeability_xx_rel_error", self.permeability_xx_rel_error),
            ("permeability_yy_rel_error", self.permeability_yy_rel_error),
            ("permeability_zz_rel_error", self.permeability_zz_rel_error),
            ("permeability_zz_over_xy", self.permeability_zz_over_xy),
            (
                "tortuosity_streamline_zz_over_xy",
                self.tortuosity_streamline_zz_over_xy,
            ),
            (
                "tortuosity_hydraulic_zz_over_xy",
                self.tortuosity_hydraulic_zz_over_xy,
            ),
            (
                "tortuosity_factor_zz_over_xy",
                self.tortuosity_factor_zz_over_xy,
            ),
            (
                "permeability_xx_confined_m2",
                self.permeability_xx_confined_m2,
            ),
            (
                "permeability_yy_confined_m2",
                self.permeability_yy_confined_m2,
            ),
            (
                "permeability_zz_confined_m2",
                self.permeability_zz_confined_m2,
            ),
            (
                "tortuosity_streamline_xx_confined",
                self.tortuosity_streamline_xx_confined,
            ),
            (
                "tortuosity_streamline_yy_confined",
                self.tortuosity_streamline_yy_confined,
            ),
            (
                "tortuosity_streamline_zz_confined",
                self.tortuosity_streamline_zz_confined,
            ),
            (
                "tortuosity_factor_xx_confined",
                self.tortuosity_factor_xx_confined,
            ),
            (
                "tortuosity_factor_yy_confined",
                self.tortuosity_factor_yy_confined,
            ),
            (
                "tortuosity_factor_zz_confined",
                self.tortuosity_factor_zz_confined,
            ),
            ("cell_capacity_ah", self.cell_capacity_ah),
            ("cell_dod", self.cell_dod),
            ("cell_energy_wh", self.cell_energy_wh),
            ("cell_t_max_c", self.cell_t_max_c),
        ]
    }
}

/// Rows of one run, one per degree (degrees with nothing at all are kept: they
/// show what is missing as blanks).
pub fn rows_for_run(run: &RunData) -> Vec<ResultRow> {
    let dem_engine = run.dem_engine();
    run.degrees
        .iter()
        .map(|d| {
            let mut r = ResultRow {
                case: run.case_name.clone(),
                degree_pct: d.degree_pct,
                dem_engine: d
                    .packing
                    .as_ref()
                    .map(|p| p.engine.clone())
                    .or_else(|| dem_engine.clone()),
                ..ResultRow::default()
            };
            if let Some(p) = &d.packing {
                r.bed_height_m = Some(p.bed_height_m());
                r.top_pressure_pa = Some(p.top_pressure_pa);
                r.top_force_n = Some(p.top_force_n);
                r.inclination_deg_mean = p.mean_inclination_deg();
                r.bonds_broken = p.bonds_broken;
                r.spheres = Some(p.spheres.len());
                r.bodies = Some(p.bodies.len());
            }
            if let Some(ps) = &d.pore {
                // The pore stage measures the bed between the plates itself.
                r.bed_height_m = Some(ps.bed_height_m);
                r.porosity = Some(ps.porosity);
                r.porosity_voxel = Some(ps.porosity_voxel);
                r.connected_porosity_x_confined = ps.connected_porosity.get("x").copied();
                r.connected_porosity_y_confined = ps.connected_porosity.get("y").copied();
                r.connected_porosity_z_confined = ps.connected_porosity.get("z").copied();
                r.voxel_size_m = Some(ps.voxel_size_m);
                if let Some(b) = &ps.bulk {
                    if ps.voxel_size_m > 0.0 {
                        r.voxels_per_diameter = Some(b.diameter_m / ps.voxel_size_m);
                    }
                    r.porosity_bulk = Some(b.porosity);
                    r.bulk_thickness_diameters = Some(b.thickness_diameters);
                    r.bulk_note = b.too_thin.clone();
                }
            }
            let mut solvers: Vec<String> = Vec::new();
            let porosity = r.porosity;
            for (axis, dd) in &d.flow {
                let Some(t) = &dd.transport else { continue };
                if !solvers.contains(&t.solver) {
                    solvers.push(t.solver.clone());
                }
                let c = r.axis_columns(*axis);
                *c.connected_porosity_confined = Some(t.connected_porosity);
                *c.permeability_confined = Some(t.permeability_m2);
                *c.streamline_confined = t.tortuosity_streamline;
                *c.hydraulic_confined = t.tortuosity_hydraulic;
                *c.factor_confined = t.tortuosity_factor;
                let Some(b) = &t.bulk else {
                    // A record without bulk numbers: only the confined columns.
                    *c.effective_streamline = ratio(porosity, t.tortuosity_streamline);
                    *c.effective_factor = ratio(porosity, t.tortuosity_factor);
                    continue;
                };
                *c.connected_porosity = b.connected_porosity;
                *c.permeability = b.permeability_m2;
                *c.streamline = b.tortuosity_streamline;
                *c.hydraulic = b.tortuosity_hydraulic;
                *c.factor = b.tortuosity_factor;
                *c.effective_streamline = ratio(Some(b.porosity), b.tortuosity_streamline);
                *c.effective_factor = ratio(Some(b.porosity), b.tortuosity_factor);
                *c.rel_error = b.permeability_rel_error;
                *c.extrapolated = b.permeability_extrapolated_m2;
                *c.resolved = b.resolved;
            }
            if !solvers.is_empty() {
                r.flow_engine = Some(solvers.join("+"));
            }
            r.permeability_zz_over_xy = zz_over_xy(
                r.permeability_xx_m2,
                r.permeability_yy_m2,
                r.permeability_zz_m2,
            );
            r.tortuosity_streamline_zz_over_xy = zz_over_xy(
                r.tortuosity_streamline_xx,
                r.tortuosity_streamline_yy,
                r.tortuosity_streamline_zz,
            );
            r.tortuosity_hydraulic_zz_over_xy = zz_over_xy(
                r.tortuosity_hydraulic_xx,
                r.tortuosity_hydraulic_yy,
                r.tortuosity_hydraulic_zz,
            );
            r.tortuosity_factor_zz_over_xy = zz_over_xy(
                r.tortuosity_factor_xx,
                r.tortuosity_factor_yy,
                r.tortuosity_factor_zz,
            );
            if let Some(c) = &d.cell {
                r.cell_engine = Some(c.engine.clone());
                r.cell_capacity_ah = Some(c.capacity_ah);
                r.cell_dod = Some(c.dod);
                r.cell_energy_wh = Some(c.energy_wh);
                r.cell_t_max_c = Some(c.t_max_c);
            }
            r
        })
        .collect()
}

/// z over the mean of x and y; blank unless all three are there and x + y is positive.
fn zz_over_xy(x: Option<f64>, y: Option<f64>, z: Option<f64>) -> Option<f64> {
    match (x, y, z) {
        (Some(x), Some(y), Some(z)) if x + y > 0.0 => Some(z / (0.5 * (x + y))),
        _ => None,
    }
}

/// ε / τ, eq. 23–24; blank when either is missing or τ is not positive.
fn ratio(eps: Option<f64>, tau: Option<f64>) -> Option<f64> {
    match (eps, tau) {
        (Some(e), Some(t)) if t > 0.0 => Some(e / t),
        _ => None,
    }
}

/// Write `rows` as CSV with the pinned header (serde field order).
pub fn write_csv(path: &Path, rows: &[ResultRow]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    if rows.is_empty() {
        // csv writes the header with the first record; write it by hand.
        w.write_record(header()).map_err(|e| csv_err(path, e))?;
    }
    for r in rows {
        w.serialize(r).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))?;
    Ok(())
}

fn csv_err(path: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        other => Error::input(path, format!("{other:?}")),
    }
}

/// The full CSV header (pinned columns, then the extras), from the struct itself.
pub fn header() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Serialising a default row yields the header line first.
    let _ = w.serialize(ResultRow::default());
    let bytes = w.into_inner().unwrap_or_default();
    let text = String::from_utf8_lossy(&bytes);
    text.lines()
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect()
}

/// Provenance of one run in `results.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunProvenance {
    pub run_dir: String,
    pub case: String,
    /// blake3 of `case.resolved.toml`.
    pub case_hash_blake3: Option<String>,
    pub case_schema: Option<i64>,
    /// (stage, item, engine, engine version) of every finished item.
    pub engines: Vec<EngineUse>,
    /// Summed wall time per stage (s).
    pub stage_wall_s: BTreeMap<String, f64>,
    /// Flow solver iterations and convergence per degree and direction.
    pub solves: Vec<SolveRecord>,
    /// `dem/dem.json` as the engine wrote it.
    pub dem: Option<serde_json::Value>,
    pub missing: Vec<String>,
    /// How the numbers were made, and every stage's warnings and notes.
    #[serde(default)]
    pub methods: super::methods::Methods,
}

/// One engine use, from a manifest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EngineUse {
    pub stage: String,
    pub item: String,
    pub engine: String,
    pub engine_version: String,
    pub calsim_version: String,
    pub wall_s: f64,
}

/// How one flow solve went.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SolveRecord {
    pub degree_pct: f64,
    pub direction: String,
    pub solver: String,
    pub cells: usize,
    pub iterations: usize,
    pub converged: bool,
    pub wall_s: f64,
}

/// `results.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultsFile {
    pub calsim_version: String,
    pub columns: Vec<String>,
    pub runs: Vec<RunProvenance>,
    pub rows: Vec<ResultRow>,
}

/// Provenance of `run` (engines and versions from the manifests, timings, solves).
pub fn provenance(run: &RunData) -> RunProvenance {
    let engines = run
        .manifests
        .iter()
        .map(|m: &Manifest| EngineUse {
            stage: m.stage.clone(),
            item: m.item.clone(),
            engine: m.engine.clone(),
            engine_version: m.engine_version.clone(),
            calsim_version: m.calsim_version.clone(),
            wall_s: m.wall_s,
        })
        .collect();
    let mut stage_wall_s: BTreeMap<String, f64> = BTreeMap::new();
    for m in &run.manifests {
        *stage_wall_s.entry(m.stage.clone()).or_default() += m.wall_s;
    }
    let mut solves = Vec::new();
    for d in &run.degrees {
        for (axis, dd) in &d.flow {
            if let Some(t) = &dd.transport {
                solves.push(SolveRecord {
                    degree_pct: d.degree_pct,
                    direction: axis.name().to_string(),
                    solver: t.solver.clone(),
                    cells: t.cells,
                    iterations: t.iterations,
                    converged: t.converged,
                    wall_s: t.wall_s,
                });
            }
        }
    }
    RunProvenance {
        run_dir: run.dir.display().to_string(),
        case: run.case_name.clone(),
        case_hash_blake3: run.case_hash.clone(),
        case_schema: run.case_schema,
        engines,
        stage_wall_s,
        solves,
        dem: run.dem_info.clone(),
        missing: run.missing.clone(),
        methods: super::methods::methods(run),
    }
}

/// Write `results.json`.
pub fn write_json(path: &Path, runs: &[RunData], rows: &[ResultRow]) -> Result<()> {
    let file = ResultsFile {
        calsim_version: crate::VERSION.to_string(),
        columns: header(),
        runs: runs.iter().map(provenance).collect(),
        rows: rows.to_vec(),
    };
    let text = serde_json::to_string_pretty(&file)
        .map_err(|e| Error::input(path, format!("cannot serialise results: {e}")))?;
    std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}

fn fmt_opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "–".to_string())
}

/// The human-readable `summary.md`.
pub fn summary_markdown(runs: &[RunData], rows: &[ResultRow], plots: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# calsim results\n");
    let _ = writeln!(s, "calsim {}\n", crate::VERSION);
    for run in runs {
        let prov = provenance(run);
        let _ = writeln!(s, "## {}\n", run.case_name);
        let _ = writeln!(s, "- run directory: `{}`", run.dir.display());
        if let Some(h) = &run.case_hash {
            let _ = writeln!(s, "- case hash (blake3 of case.resolved.toml): `{h}`");
        }
        for (stage, w) in &prov.stage_wall_s {
            let _ = writeln!(s, "- {stage} wall time: {w:.1} s");
        }
        let unconverged: Vec<String> = prov
            .solves
            .iter()
            .filter(|x| !x.converged)
            .map(|x| format!("{} % {}", x.degree_pct, x.direction))
            .collect();
        if !unconverged.is_empty() {
            let _ = writeln!(
                s,
                "- **flow solves that did not converge**: {}",
                unconverged.join(", ")
            );
        }
        let warnings = prov
            .methods
            .notes
            .iter()
            .filter(|n| n.severity == super::methods::Severity::Warning)
            .count();
        if warnings > 0 {
            let _ = writeln!(
                s,
                "- **{warnings} warning(s)**: see Warnings and notes below"
            );
        }
        if run.missing.is_empty() {
            let _ = writeln!(s, "- every stage finished");
        } else {
            let _ = writeln!(s, "- **not finished**: {}", run.missing.join("; "));
        }
        let run_rows: Vec<&ResultRow> = rows.iter().filter(|r| r.case == run.case_name).collect();
        if let Some(r) = run_rows.iter().find(|r| r.voxel_size_m.is_some()) {
            let _ = writeln!(
                s,
                "- voxel: {} µm, {} voxels per particle diameter",
                fmt_opt(r.voxel_size_m, |h| format!("{:.4}", h * 1e6)),
                fmt_opt(r.voxels_per_diameter, |v| format!("{v:.1}")),
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "Bulk of the bed (the interior away from both plates, docs/bulk.md); K with its estimated \
             resolution error, * where it misses the case's target:\n"
        );
        let _ = writeln!(
            s,
            "| degree % | porosity | porosity (bulk) | K_xx (m²) | K_yy (m²) | K_zz (m²) | τ_xx | τ_yy | τ_zz | τ_f,xx | τ_f,yy | τ_f,zz | inclination (°) | top pressure (Pa) |"
        );
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        let e = |v: Option<f64>| fmt_opt(v, |x| format!("{x:.3e}"));
        let f4 = |v: Option<f64>| fmt_opt(v, |x| format!("{x:.4}"));
        let k = |v: Option<f64>, err: Option<f64>, ok: Option<bool>| match (v, err) {
            (Some(v), Some(err)) => format!(
                "{v:.3e} ± {:.1} %{}",
                100.0 * err,
                if ok == Some(false) { " *" } else { "" }
            ),
            (v, _) => e(v),
        };
        for r in &run_rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.degree_pct,
                f4(r.porosity),
                f4(r.porosity_bulk),
                k(
                    r.permeability_xx_m2,
                    r.permeability_xx_rel_error,
                    r.resolved_xx
                ),
                k(
                    r.permeability_yy_m2,
                    r.permeability_yy_rel_error,
                    r.resolved_yy
                ),
                k(
                    r.permeability_zz_m2,
                    r.permeability_zz_rel_error,
                    r.resolved_zz
                ),
                f4(r.tortuosity_streamline_xx),
                f4(r.tortuosity_streamline_yy),
                f4(r.tortuosity_streamline_zz),
                f4(r.tortuosity_factor_xx),
                f4(r.tortuosity_factor_yy),
                f4(r.tortuosity_factor_zz),
                fmt_opt(r.inclination_deg_mean, |x| format!("{x:.1}")),
                e(r.top_pressure_pa),
            );
        }
        let _ = writeln!(s);
        for r in run_rows.iter().filter(|r| r.bulk_note.is_some()) {
            let _ = writeln!(
                s,
                "- {} %: no bulk numbers: {}",
                r.degree_pct,
                r.bulk_note.as_deref().unwrap_or_default()
            );
        }
        let _ = writeln!(
            s,
            "\nAs confined between the plates (whole bed; plates as no-slip walls along it, inlet-outlet through it):\n"
        );
        let _ = writeln!(
            s,
            "| degree % | K_xx (m²) | K_yy (m²) | K_zz (m²) | τ_xx | τ_yy | τ_zz | τ_f,xx | τ_f,yy | τ_f,zz |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for r in &run_rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.degree_pct,
                e(r.permeability_xx_confined_m2),
                e(r.permeability_yy_confined_m2),
                e(r.permeability_zz_confined_m2),
                f4(r.tortuosity_streamline_xx_confined),
                f4(r.tortuosity_streamline_yy_confined),
                f4(r.tortuosity_streamline_zz_confined),
                f4(r.tortuosity_factor_xx_confined),
                f4(r.tortuosity_factor_yy_confined),
                f4(r.tortuosity_factor_zz_confined),
            );
        }
        let _ = writeln!(s);
        s.push_str(&super::methods::markdown(&prov.methods));
    }
    let _ = writeln!(
        s,
        "Permeability is Darcy's with the superficial velocity (seed eq. 22); τ is the flux-weighted \
         streamline tortuosity (eq. 21), τ_f the diffusive tortuosity factor (D_eff = D ε / τ_f, \
         TauFactor's convention). Porosity is the whole bed's (the seed's); the bulk columns use \
         the bulk region's. Blank (–) = not computed. Every column is in `results.csv`.\n"
    );
    if !plots.is_empty() {
        let _ = writeln!(s, "## Figures\n");
        for p in plots {
            let _ = writeln!(s, "- [{p}]({p})");
        }
    }
    s
}

/// A compact aligned table of the main columns, for the terminal (`calsim demo`, `collect`).
pub fn terminal_table(rows: &[ResultRow]) -> String {
    let multi = rows
        .first()
        .is_some_and(|first| rows.iter().any(|r| r.case != first.case));
    let mut head: Vec<String> = Vec::new();
    if multi {
        head.push("case".into());
    }
    for h in [
        "degree %", "porosity", "K_xx m²", "K_yy m²", "K_zz m²", "τ_xx", "τ_yy", "τ_zz", "incl °",
    ] {
        head.push(h.into());
    }
    let e = |v: Option<f64>| fmt_opt(v, |x| format!("{x:.3e}"));
    let f = |v: Option<f64>| fmt_opt(v, |x| format!("{x:.4}"));
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let mut c = Vec::new();
            if multi {
                c.push(r.case.clone());
            }
            c.extend([
                format!("{}", r.degree_pct),
                f(r.porosity),
                e(r.permeability_xx_m2),
                e(r.permeability_yy_m2),
                e(r.permeability_zz_m2),
                f(r.tortuosity_streamline_xx),
                f(r.tortuosity_streamline_yy),
                f(r.tortuosity_streamline_zz),
                fmt_opt(r.inclination_deg_mean, |x| format!("{x:.1}")),
            ]);
            c
        })
        .collect();
    let mut w = vec![0; head.len()];
    for row in std::iter::once(&head).chain(&body) {
        for (i, c) in row.iter().enumerate() {
            w[i] = w[i].max(c.chars().count());
        }
    }
    let mut s = String::new();
    for row in std::iter::once(&head).chain(&body) {
        let line: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{}{c}", " ".repeat(w[i] - c.chars().count())))
            .collect();
        let _ = writeln!(s, "{}", line.join("  "));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_table_aligns_and_blanks() {
        let rows = vec![
            ResultRow {
                case: "a".into(),
                degree_pct: 0.0,
                porosity: Some(0.45),
                permeability_xx_m2: Some(1.5e-13),
                ..ResultRow::default()
            },
            ResultRow {
                case: "a".into(),
                degree_pct: 10.0,
                ..ResultRow::default()
            },
        ];
        let t = terminal_table(&rows);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[1].contains("0.4500") && lines[1].contains("1.500e-13"));
        assert!(lines[2].contains('–'));
        let w: Vec<usize> = lines.iter().map(|l| l.chars().count()).collect();
        assert!(w.iter().all(|x| *x == w[0]), "{t}");
        assert_eq!(terminal_table(&[]).lines().count(), 1);
    }

    #[test]
    fn header_starts_with_the_pinned_columns() {
        let h = header();
        assert_eq!(&h[..PINNED_COLUMNS.len()], &PINNED_COLUMNS[..]);
        assert!(h.len() > PINNED_COLUMNS.len());
    }

    #[test]
    fn zz_over_xy_needs_all_three() {
        assert_eq!(zz_over_xy(Some(1.0), Some(3.0), Some(4.0)), Some(2.0));
        assert_eq!(zz_over_xy(Some(1.0), None, Some(4.0)), None);
        assert_eq!(zz_over_xy(Some(0.0), Some(0.0), Some(4.0)), None);
    }

    #[test]
    fn ratio_needs_both() {
        assert_eq!(ratio(Some(0.4), Some(2.0)), Some(0.2));
        assert_eq!(ratio(None, Some(2.0)), None);
        assert_eq!(ratio(Some(0.4), Some(0.0)), None);
    }
}
