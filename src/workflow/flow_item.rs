//! One flow item of a run (one degree, one direction): the bed solved as confined between its
//! plates, its bulk numbers read inside the bulk region, and a companion solve on a grid twice
//! as coarse for the resolution estimate of the bulk permeability.
//!
//! - Along the bed (x, y) the plates are no-slip walls (one solid layer each,
//!   [`crate::pore::plates`]); through the bed (z) the flow is inlet-outlet with reservoirs.
//!   These are the *confined* numbers (the pinned fields of [`DirectionTransport`]).
//! - The same solved fields give the *bulk* numbers ([`crate::metrics::bulk`]) in the region
//!   of `pore.json` ([`crate::pore::bulk`]): flux over gradient inside the region, so both
//!   directions measure the region's resistance under a mean gradient and no cut face enters.
//! - The diffusive tortuosity factor is solved on the bed's pore voxels (TauFactor's
//!   convention, ε the image's pore fraction) and read the same two ways.
//! - Resolution: the packing is voxelised again at twice the voxel edge and solved the same
//!   way; the two bulk permeabilities give a Richardson estimate of the error, with the order
//!   of the wall treatment measured in `docs/bulk.md`
//!   (`crate::case::resolution::convergence_order`).

use super::engines::{add_effective_transport, flow_solver, transport_options};
use crate::case::{Case, FlowEngine};
use crate::flow::{DiffusionInfo, DiffusionParams};
use crate::metrics::bulk::{
    window_connected_porosity, window_diffusive_factor, window_hydraulic_tortuosity,
    window_permeability,
};
use crate::metrics::tracer::{streamline_tortuosity_in, TracerParams};
use crate::metrics::transport::transport_direction;
use crate::model::{
    Axis, BulkRegion, BulkTransport, DirectionTransport, FlowField, FlowSolver, Packing, VoxelGrid,
};
use crate::Result;
use std::path::{Path, PathBuf};

/// Everything a flow item needs besides the case.
#[derive(Debug, Clone)]
pub struct FlowItem<'a> {
    pub grid: &'a VoxelGrid,
    pub axis: Axis,
    pub engine: FlowEngine,
    /// Item directory `flow/<deg>/<dir>/` (external engines write their case here).
    pub dir: PathBuf,
    pub log_dir: PathBuf,
    pub threads: usize,
    /// The degree's packing: sub-voxel walls (`[flow] subvoxel`), the bed's true height and
    /// the coarse companion grid come from it (None: neither is available).
    pub packing: Option<&'a Packing>,
    /// The bulk region from `pore.json` (None: no bulk numbers).
    pub bulk: Option<&'a BulkRegion>,
    /// Particle diameter the bulk rule is measured in (m).
    pub diameter_m: f64,
}

/// One solve of a bed grid and what the bulk measurement needs from it.
struct BedSolve {
    transport: DirectionTransport,
    field: Option<FlowField>,
    /// Solve-grid z layers below the bed's layer 0 (plate wall or inlet reservoir).
    layer_offset: usize,
    diffusion: Option<DiffusionInfo>,
}

/// Solve one direction of one degree: confined numbers, bulk numbers, resolution estimate.
pub fn run_flow(
    case: &Case,
    item: &FlowItem<'_>,
) -> Result<(DirectionTransport, Option<FlowField>)> {
    let solved = solve_bed(case, item, item.grid, &item.dir, true)?;
    let mut t = solved.transport.clone();
    if case.flow.subvoxel && item.engine != FlowEngine::Native {
        t.extra.insert(
            "subvoxel".into(),
            serde_json::json!("ignored: [flow] subvoxel applies to the native engine only; this engine used staircase voxel walls"),
        );
    }
    add_effective_transport(&mut t, item.grid.porosity());
    if let Some(region) = item.bulk {
        let mut bulk = bulk_numbers(&solved, item.grid, region, item.axis);
        if bulk.permeability_m2.is_some() {
            resolution_estimate(case, item, &mut bulk)?;
        }
        t.bulk = Some(bulk);
    }
    Ok((t, solved.field))
}

/// The flow solver of an item on the grid it is solved on (`plates`: the grid carries the
/// plate layers): with `[flow] subvoxel` the native engine gets the packing's surfaces.
fn item_solver(
    case: &Case,
    item: &FlowItem<'_>,
    grid: &VoxelGrid,
    plates: bool,
) -> Result<Box<dyn FlowSolver>> {
    if !(case.flow.subvoxel && item.engine == FlowEngine::Native) {
        return Ok(flow_solver(item.engine));
    }
    let packing = item.packing.ok_or_else(|| {
        crate::Error::stage(
            "flow",
            "[flow] subvoxel = true needs the degree's packing (dem/packing-<deg>.json)",
        )
    })?;
    let surfaces = crate::flow::SolidSurfaces::from_packing(packing, grid, plates);
    Ok(Box::new(
        crate::flow::NativeStokes::new(crate::flow::StokesParams::default())
            .with_surfaces(surfaces),
    ))
}

/// Solve `grid` (a bed between its plates) along the item's direction, confined; with
/// `diffusion` also the tortuosity factor on its pore voxels.
fn solve_bed(
    case: &Case,
    item: &FlowItem<'_>,
    grid: &VoxelGrid,
    dir: &Path,
    diffusion: bool,
) -> Result<BedSolve> {
    let workdir = match item.engine {
        FlowEngine::Openfoam => Some(dir.to_path_buf()),
        FlowEngine::Native => None,
    };
    let mut opts = transport_options(case, workdir, Some(item.log_dir.clone()), item.threads);
    opts.axes = vec![item.axis];
    let (mut t, field, layer_offset) = if item.axis == Axis::Z {
        let solver = item_solver(case, item, grid, false)?;
        let (t, field) = transport_direction(grid, item.axis, &opts, solver.as_ref(), None)?;
        let offset = field
            .as_ref()
            .map(|f| f.shape[2].saturating_sub(grid.shape[2]) / 2)
            .unwrap_or(0);
        (t, field, offset)
    } else {
        // Along the bed the plates are walls: solve on the grid with plate layers and
        // rescale what is normalised by the whole cross-section to the bed's true height.
        let walls = crate::pore::plates::with_plate_walls(grid);
        let solver = item_solver(case, item, &walls.grid, true)?;
        let (mut t, field) =
            transport_direction(&walls.grid, item.axis, &opts, solver.as_ref(), None)?;
        let area_factor = match item.packing {
            Some(p) if p.bed_height_m() > 0.0 => {
                walls.grid.shape[2] as f64 * grid.voxel_size_m / p.bed_height_m()
            }
            _ => walls.area_factor,
        };
        t.permeability_m2 *= area_factor;
        t.connected_porosity *= area_factor;
        t.extra.insert(
            "plates".into(),
            serde_json::json!("walls: one solid voxel layer per plate added for flow along the bed; permeability and connected porosity refer to the bed's cross-section at its true height"),
        );
        (t, field, 1)
    };
    let mut info = None;
    if diffusion {
        let pore: Vec<bool> = grid.solid.iter().map(|s| !s).collect();
        let d =
            crate::flow::tortuosity_factor(grid, &pore, item.axis, &DiffusionParams::default())?;
        t.tortuosity_factor = d.tau_factor.is_finite().then_some(d.tau_factor);
        t.extra.insert(
            "tortuosity_factor_iterations".into(),
            serde_json::json!(d.iterations),
        );
        t.extra.insert(
            "tortuosity_factor_converged".into(),
            serde_json::json!(d.converged),
        );
        info = Some(d);
    }
    Ok(BedSolve {
        transport: t,
        field,
        layer_offset,
        diffusion: info,
    })
}

/// Thickness (layers) of the end slabs a gradient through the bed is taken between: one
/// particle diameter.
fn slab_layers(region: &BulkRegion, grid: &VoxelGrid) -> usize {
    ((region.diameter_m / grid.voxel_size_m).round() as usize).max(1)
}

/// The bulk numbers of a solved bed in `region` (bed-grid layers).
fn bulk_numbers(
    solved: &BedSolve,
    grid: &VoxelGrid,
    region: &BulkRegion,
    axis: Axis,
) -> BulkTransport {
    let mut bulk = BulkTransport {
        z_layers: region.z_layers,
        z_lo_m: region.z_lo_m,
        z_hi_m: region.z_hi_m,
        thickness_diameters: region.thickness_diameters,
        porosity: region.porosity,
        ..BulkTransport::default()
    };
    if let Some(why) = &region.too_thin {
        bulk.notes.push(why.clone());
        return bulk;
    }
    let Some(field) = &solved.field else {
        bulk.connected_porosity = Some(0.0);
        bulk.permeability_m2 = Some(0.0);
        bulk.notes.push(format!(
            "no pore path percolates along {axis}: permeability 0"
        ));
        return bulk;
    };
    let window = region.shifted(solved.layer_offset);
    let slab = slab_layers(region, grid);
    bulk.connected_porosity = window_connected_porosity(field.shape, &field.fluid, window.clone());
    bulk.permeability_m2 = window_permeability(field, window.clone(), slab);
    let tr = streamline_tortuosity_in(field, &TracerParams::default(), Some(window.clone()));
    bulk.tortuosity_streamline = tr.mean.is_finite().then_some(tr.mean);
    bulk.tortuosity_hydraulic = window_hydraulic_tortuosity(field, window);
    if let Some(d) = &solved.diffusion {
        let a = axis.index();
        let n = grid.shape;
        let cross = (n[0] * n[1] * n[2] / n[a]) as f64;
        let total_flux = d.porosity * cross / (d.tau_factor * n[a] as f64);
        let pore: Vec<bool> = grid.solid.iter().map(|s| !s).collect();
        bulk.tortuosity_factor = window_diffusive_factor(
            grid.shape,
            &pore,
            &d.concentration,
            axis,
            region.layers(),
            slab,
            region.porosity,
            total_flux,
        );
    }
    bulk
}

/// The companion solve on a grid twice as coarse and the Richardson estimate of the bulk
/// permeability's error (needs the packing, to voxelise it again).
fn resolution_estimate(case: &Case, item: &FlowItem<'_>, bulk: &mut BulkTransport) -> Result<()> {
    let target = case.flow.target_rel_error;
    let Some(k) = bulk.permeability_m2.filter(|k| *k > 0.0) else {
        return Ok(());
    };
    if !case.flow.resolution_check {
        bulk.notes
            .push("no resolution estimate: [flow] resolution_check = false".into());
        return Ok(());
    }
    let Some(packing) = item.packing else {
        bulk.notes
            .push("no resolution estimate: the degree's packing is not available".into());
        return Ok(());
    };
    let h = item.grid.voxel_size_m;
    // The estimate is an addition: a companion grid that cannot be built (too large, or a
    // voxel size the checks refuse) is a note, and the item's numbers stand.
    let coarse = match crate::pore::voxelise(packing, 2.0 * h) {
        Ok(g) => g,
        Err(e) => {
            bulk.notes.push(format!(
                "no resolution estimate: the coarse companion grid could not be built: {e}"
            ));
            return Ok(());
        }
    };
    let region = crate::pore::bulk::bulk_layers(&coarse, item.diameter_m, &case.pore.bulk_rule());
    if region.too_thin.is_some() || region.z_layers[1] <= region.z_layers[0] + 1 {
        bulk.notes
            .push("no resolution estimate: the bulk region of the coarse grid is too thin".into());
        return Ok(());
    }
    let coarse_item = FlowItem {
        grid: &coarse,
        ..item.clone()
    };
    // The estimate is an addition: a companion that fails leaves the item's numbers standing.
    let solved = match solve_bed(case, &coarse_item, &coarse, &item.dir.join("coarse"), false) {
        Ok(s) => s,
        Err(e) => {
            bulk.notes.push(format!(
                "no resolution estimate: the coarse companion solve failed: {e}"
            ));
            return Ok(());
        }
    };
    let k_coarse = solved.field.as_ref().and_then(|f| {
        window_permeability(
            f,
            region.shifted(solved.layer_offset),
            slab_layers(&region, &coarse),
        )
    });
    bulk.coarse_voxel_size_m = Some(coarse.voxel_size_m);
    bulk.permeability_coarse_m2 = k_coarse;
    let Some(kc) = k_coarse.filter(|v| *v > 0.0) else {
        bulk.notes
            .push("no resolution estimate: nothing percolates on the coarse grid".into());
        return Ok(());
    };
    let p = crate::case::resolution::convergence_order(
        case.flow.subvoxel && item.engine == FlowEngine::Native,
    );
    let r = coarse.voxel_size_m / h;
    let k_ext = k + (k - kc) / (r.powf(p) - 1.0);
    bulk.convergence_order = Some(p);
    bulk.permeability_extrapolated_m2 = Some(k_ext);
    if k_ext > 0.0 {
        let rel = (k - k_ext).abs() / k_ext;
        bulk.permeability_rel_error = Some(rel);
        bulk.resolved = Some(rel <= target);
    }
    Ok(())
}
