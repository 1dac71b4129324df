//! The glue between the workflow and the engines of each stage.
//!
//! Each function here runs one stage item with the chosen engine and returns
//! the shared data types; the workflow ([`super::run`]) decides what to run,
//! writes the outputs and the manifests. An engine that is not built yet
//! `calsim run` keeps every finished item when one fails.

use super::rundir::RunDir;
use crate::case::{Case, DemEngine, FlowEngine};
use crate::metrics::transport::TransportOptions;
use crate::model::{Axis, DirectionTransport, FlowSolver, Packing, PoreSummary, VoxelGrid};
use crate::Result;
use std::path::PathBuf;

pub use crate::case::cell::CellEngine;

/// Name of a DEM engine as written in manifests.
pub fn dem_engine_name(e: DemEngine) -> &'static str {
    match e {
        DemEngine::Native => "native",
        DemEngine::Liggghts => "liggghts",
    }
}

/// Name of a flow engine as written in manifests.
pub fn flow_engine_name(e: FlowEngine) -> &'static str {
    match e {
        FlowEngine::Native => "native",
        FlowEngine::Openfoam => "openfoam",
    }
}

/// Progress of a long item: fraction done in [0, 1] and a short message.
pub type Progress<'a> = &'a mut (dyn FnMut(f64, &str) + Send);

/// What the DEM stage delivers.
#[derive(Debug, Clone)]
pub struct DemStageOutput {
    pub packings: Vec<Packing>,
    /// (time_s, strain, top_z_m, top_force_n, top_pressure_pa) of the top plate.
    pub pressure_history: Vec<[f64; 5]>,
    /// Engine information for `dem/dem.json`.
    pub info: serde_json::Value,
    pub engine_version: String,
    /// Approximations and warnings the engine wants users to see.
    pub notes: Vec<String>,
}

/// Render the inputs of external engines that depend only on the case
/// (LIGGGHTS decks), so users can run them by hand.
pub fn render_external_inputs(case: &Case, run_dir: &RunDir) -> Result<Vec<PathBuf>> {
    let dir = run_dir.liggghts_dir();
    let params = crate::engine::liggghts::LiggghtsParams::from_case(case)?;
    crate::engine::liggghts::prepare(&params, &dir)?;
    Ok(vec![PathBuf::from("dem/liggghts")])
}

fn dem_progress_message(p: &crate::dem::DemProgress) -> String {
    format!(
        "{:?}: {:.1} % reached, step {}",
        p.phase, p.degree_reached_pct, p.step
    )
}

/// The DEM progress message with an ETA: the steps still to go (of the case's
/// [`super::dem_estimate::DemEstimate`]) at the pace of the steps so far.
fn dem_progress_with_eta(
    p: &crate::dem::DemProgress,
    estimated_steps: Option<f64>,
    started: std::time::Instant,
) -> String {
    let base = dem_progress_message(p);
    let done = p.step as f64;
    match estimated_steps {
        Some(total) if done > 0.0 && total > done => {
            let eta = started.elapsed().as_secs_f64() * (total - done) / done;
            format!(
                "{base} of about {total:.2e}, ETA {}",
                super::dem_estimate::format_duration(eta)
            )
        }
        Some(total) if done > 0.0 => format!("{base}, past the estimated {total:.2e} steps"),
        _ => base,
    }
}

/// Run the DEM stage with `engine`.
pub fn run_dem(
    engine: DemEngine,
    case: &Case,
    run_dir: &RunDir,
    progress: Progress<'_>,
) -> Result<DemStageOutput> {
    match engine {
        DemEngine::Native => {
            let params = crate::dem::DemParams::from_case(case);
            let estimated = super::dem_estimate::DemEstimate::of_case(case).map(|e| e.steps());
            let started = std::time::Instant::now();
            let out = crate::dem::run(&params, &mut |p| {
                progress(p.fraction, &dem_progress_with_eta(&p, estimated, started))
            })?;
            Ok(native_dem_output(out))
        }
        DemEngine::Liggghts => {
            let params = crate::engine::liggghts::LiggghtsParams::from_case(case)?;
            let out = crate::engine::liggghts::run(
                &params,
                &run_dir.liggghts_dir(),
                &run_dir.logs(),
                progress,
            )?;
            Ok(liggghts_dem_output(out, &params))
        }
    }
}

/// Calender a given settled packing with `engine` (for cross-validation);
/// the LIGGGHTS engine works in `work_dir`.
pub fn calender_dem_from(
    engine: DemEngine,
    case: &Case,
    settled: &Packing,
    work_dir: &std::path::Path,
    log_dir: &std::path::Path,
    progress: Progress<'_>,
) -> Result<DemStageOutput> {
    match engine {
        DemEngine::Native => {
            let params = crate::dem::DemParams::from_case(case);
            let out = crate::dem::calender_from(&params, settled, &mut |p| {
                progress(p.fraction, &dem_progress_message(&p))
            })?;
            Ok(native_dem_output(out))
        }
        DemEngine::Liggghts => {
            let params = crate::engine::liggghts::LiggghtsParams::from_case(case)?;
            let out = crate::engine::liggghts::calender_from(
                &params, settled, work_dir, log_dir, progress,
            )?;
            Ok(liggghts_dem_output(out, &params))
        }
    }
}

fn native_dem_output(out: crate::dem::DemOutput) -> DemStageOutput {
    let mut notes = out.info.notes.clone();
    notes.extend(out.info.warnings.iter().map(|w| format!("warning: {w}")));
    DemStageOutput {
        pressure_history: out
            .pressure_history
            .iter()
            .map(|s| {
                [
                    s.time_s,
                    s.strain,
                    s.top_z_m,
                    s.top_force_n,
                    s.top_pressure_pa,
                ]
            })
            .collect(),
        info: serde_json::to_value(&out.info).unwrap_or_default(),
        engine_version: format!("calsim {}", crate::VERSION),
        notes,
        packings: out.packings,
    }
}

/// The LIGGGHTS stage output; `dem.json` records the deck's time step, plate speed and
/// gravities beside the run's facts so the report states what ran.
fn liggghts_dem_output(
    out: crate::engine::liggghts::LiggghtsOutput,
    params: &crate::engine::liggghts::LiggghtsParams,
) -> DemStageOutput {
    DemStageOutput {
        pressure_history: out
            .pressure_history
            .iter()
            .map(|&(a, b, c, d, e)| [a, b, c, d, e])
            .collect(),
        info: serde_json::json!({
            "engine": "liggghts",
            "version": out.version,
            "steps": out.steps,
            "wall_s": out.wall_s,
            "clump_volume_errors": out.clump_volume_errors,
            "command": out.command,
            "notes": out.notes,
            "timestep_s": params.timestep_s,
            "plate_speed_m_s": params.plate_speed_m_s,
            "gravity_m_s2": params.gravity_m_s2,
            "settle_gravity_m_s2": params.settle_gravity_m_s2,
        }),
        engine_version: out.version.clone(),
        notes: out.notes.clone(),
        packings: out.packings,
    }
}

/// Voxelise one packing: its summary (with the bulk region) and solid image.
pub fn run_pore(case: &Case, packing: &Packing) -> Result<(PoreSummary, VoxelGrid)> {
    let (mut summary, grid) = crate::pore::summarise(packing, case.pore.voxel_size_um * 1e-6)?;
    summary.degree_pct = packing.degree_pct;
    summary.bulk = Some(crate::pore::bulk::bulk_layers(
        &grid,
        particle_diameter_m(case),
        &case.pore.bulk_rule(),
    ));
    Ok((summary, grid))
}

/// The particle diameter lengths in the bed are measured in: the Sauter mean diameter for
/// spheres; for ellipsoids the diameter of the sphere of equal volume.
pub fn particle_diameter_m(case: &Case) -> f64 {
    2.0 * cell_particle_radius_m(case)
}

/// Transport options of a case's `[flow]` block.
pub fn transport_options(
    case: &Case,
    workdir: Option<PathBuf>,
    log_dir: Option<PathBuf>,
    threads: usize,
) -> TransportOptions {
    let f = &case.flow;
    TransportOptions {
        axes: f.directions.clone(),
        boundary: [f.boundary_xy, f.boundary_xy, f.boundary_z],
        viscosity_pa_s: f.viscosity_pa_s,
        density_kg_m3: f.density_kg_m3,
        reynolds: f.reynolds,
        reservoir_voxels: f.reservoir_voxels,
        workdir,
        log_dir,
        threads,
        ..TransportOptions::default()
    }
}

/// The flow solver of an engine.
pub fn flow_solver(engine: FlowEngine) -> Box<dyn FlowSolver> {
    match engine {
        FlowEngine::Native => Box::new(crate::flow::NativeStokes::new(
            crate::flow::StokesParams::default(),
        )),
        FlowEngine::Openfoam => Box::new(crate::engine::openfoam::OpenFoamSolver::default()),
    }
}

/// The diffusive tortuosity factor, always from the native diffusion solver
/// (OpenFOAM has no counterpart in this pipeline).
pub fn factor_fn(grid: &VoxelGrid, fluid: &[bool], axis: Axis) -> Result<(f64, usize, bool)> {
    crate::flow::tortuosity_factor_default(grid, fluid, axis)
}

/// ε/τ (seed eq. 23–24) for both tortuosities, labelled, in the extras.
pub fn add_effective_transport(t: &mut DirectionTransport, porosity: f64) {
    if let Some(tau) = t.tortuosity_streamline {
        t.extra.insert(
            "effective_transport_streamline".into(),
            serde_json::json!(crate::flow::effective_transport(porosity, tau)),
        );
    }
    if let Some(tau) = t.tortuosity_factor {
        t.extra.insert(
            "effective_transport_factor".into(),
            serde_json::json!(crate::flow::effective_transport(porosity, tau)),
        );
    }
}

/// Engine version strings for manifests.
pub fn flow_engine_version(engine: FlowEngine) -> String {
    match engine {
        FlowEngine::Native => format!("calsim {}", crate::VERSION),
        FlowEngine::Openfoam => "OpenFOAM v1912".into(),
    }
}

/// Write a solid mask as `.npy` (u8, numpy C order, array axis 0 = x).
pub fn write_solid_npy(grid: &VoxelGrid, path: &std::path::Path) -> Result<()> {
    // Written under a temporary name, then renamed: a half-written mask never looks finished.
    let tmp = path.with_extension("npy.tmp");
    crate::io::image::write_npy_mask(grid, &tmp)?;
    std::fs::rename(&tmp, path).map_err(|e| crate::Error::io(path, e))
}

/// Read a solid mask written by [`write_solid_npy`].
pub fn read_solid_npy(path: &std::path::Path, voxel_size_m: f64) -> Result<VoxelGrid> {
    let mut grid = crate::io::image::read_image(path, &crate::io::image::ImageOptions::default())?;
    grid.voxel_size_m = voxel_size_m;
    Ok(grid)
}

/// Run the cell model with `case.engine` for one degree in `item_dir` (= `RUNDIR/cell/<deg>`;
/// PyBaMM works in its `pybamm/` subdirectory, logs go to `log_dir/cell-<deg>.log`) and
/// write `cell.json` atomically. `engine = "none"` is a usage error.
pub fn run_cell(
    case: &crate::case::cell::CellCase,
    inputs: &crate::cell::CellInputs,
    item_dir: &std::path::Path,
    log_dir: &std::path::Path,
) -> Result<crate::model::CellResult> {
    let result = match case.engine {
        CellEngine::Native => crate::cell::native::run(case, inputs)?,
        CellEngine::Pybamm => {
            crate::engine::pybamm::run(case, inputs, &item_dir.join("pybamm"), log_dir)?
        }
        CellEngine::None => {
            return Err(crate::Error::Usage(
                "cell.engine is \"none\": choose --cell native or --cell pybamm".into(),
            ))
        }
    };
    crate::cell::write_result(&result, &item_dir.join(crate::cell::stage::CELL_JSON))?;
    Ok(result)
}

/// Particle radius the cell model uses: half the Sauter mean diameter for
/// spheres; for ellipsoids the radius of the sphere of equal volume.
pub fn cell_particle_radius_m(case: &Case) -> f64 {
    let d32 = case.particles.sauter_mean_diameter_m(case.seed);
    let shape_factor = match case.particles.shape {
        crate::case::Shape::Sphere => 1.0,
        crate::case::Shape::Ellipsoid => case.particles.aspect_ratio.cbrt(),
    };
    0.5 * d32 * shape_factor
}
