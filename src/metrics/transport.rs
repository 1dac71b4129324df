//! Transport properties of a voxel image in each requested direction: the
//! library side of `calsim transport` (the pinned [`TransportReport`] shape).
//!
//! Per direction: keep the pore voxels that percolate along it
//! ([`crate::pore::connected_fluid`]; lateral sides periodic, the flow axis periodic
//! for [`BoundaryKind::Periodic`]; [`percolating_masks`] finds them for several directions
//! with one flood fill per periodicity), solve with the given [`FlowSolver`], then
//! compute the Darcy permeability (seed eq. 22), the streamline tortuosity
//! (seed eq. 21) and the hydraulic tortuosity from the field, the same way for
//! every engine. A direction with no percolating path gets permeability 0 and no
//! solver run. The diffusive tortuosity factor comes from an optional callback
//! (the native diffusion solver), called with every pore voxel of the image (TauFactor's
//! convention: ε is the image's pore fraction, closed pores included).

use super::{hydraulic::hydraulic_tortuosity, permeability::darcy, tracer};
use crate::model::{
    Axis, BoundaryKind, DirectionTransport, FlowField, FlowRequest, FlowSolver, TransportReport,
    VoxelGrid,
};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A solve of a percolating pore space must give a positive, finite permeability and a
/// hydraulic tortuosity of at least 1 (Σ|u| ≥ Σu_axis cell by cell). Anything else — NaN,
/// infinity, 0 from an underflow — is a failure of the direction, never a number in the
/// table beside `converged = true`.
fn check_physical(request: &FlowRequest<'_>, k: f64, th: f64) -> crate::Result<()> {
    // Rounding of Σ|u| against Σu_axis on a straight duct stays far below this.
    const TAU_FLOOR: f64 = 1.0 - 1e-9;
    if k.is_finite() && k > 0.0 && th.is_finite() && th >= TAU_FLOOR {
        return Ok(());
    }
    Err(crate::Error::Stage {
        stage: "flow".into(),
        message: format!(
            "along {}: the pore space percolates, but the solve gave permeability {k:e} m² and hydraulic tortuosity {th} \
             (a permeability must be positive and finite, a tortuosity at least 1): the direction fails; \
             the SI scaling of the solve over- or underflows outside voxel size {}, viscosity {}, density {}, Reynolds {} \
             (this solve: {:e} m, {:e} Pa·s, {:e} kg/m³, {:e})",
            request.direction,
            crate::model::physical_range::VOXEL_SIZE_M.describe(),
            crate::model::physical_range::VISCOSITY_PA_S.describe(),
            crate::model::physical_range::DENSITY_KG_M3.describe(),
            crate::model::physical_range::REYNOLDS.describe(),
            request.grid.voxel_size_m,
            request.viscosity_pa_s,
            request.density_kg_m3,
            request.reynolds,
        ),
    })
}

/// The diffusive tortuosity factor of the fluid mask along an axis:
/// `(τ_f, iterations, converged)`.
pub type FactorFn<'a> = &'a dyn Fn(&VoxelGrid, &[bool], Axis) -> crate::Result<(f64, usize, bool)>;

/// How to compute transport properties.
#[derive(Debug, Clone)]
pub struct TransportOptions {
    /// Directions to solve.
    pub axes: Vec<Axis>,
    /// Boundary condition per axis (indexed by `Axis::index`).
    pub boundary: [BoundaryKind; 3],
    pub viscosity_pa_s: f64,
    pub density_kg_m3: f64,
    /// Target Reynolds number of the drive (seed: 0.001).
    pub reynolds: f64,
    /// Open voxel layers added at each end for inlet-outlet directions.
    pub reservoir_voxels: usize,
    /// Where external engines work: [`transport_direction`] uses it as the item
    /// directory (OpenFOAM writes `workdir/openfoam/`; in a run directory pass
    /// `flow/<deg>/<dir>`); [`transport_image`] uses `workdir/<d>` per direction.
    pub workdir: Option<PathBuf>,
    /// Where external engines write their logs (`None`: inside their case).
    pub log_dir: Option<PathBuf>,
    /// Threads / MPI ranks per solve.
    pub threads: usize,
    /// Streamline tracer settings.
    pub tracer: tracer::TracerParams,
}

impl Default for TransportOptions {
    /// All three axes, periodic, water-like electrolyte at the seed's Re = 0.001.
    fn default() -> Self {
        TransportOptions {
            axes: Axis::ALL.to_vec(),
            boundary: [BoundaryKind::Periodic; 3],
            viscosity_pa_s: 1e-3,
            density_kg_m3: 1000.0,
            reynolds: 1e-3,
            reservoir_voxels: 4,
            workdir: None,
            log_dir: None,
            threads: 1,
            tracer: tracer::TracerParams::default(),
        }
    }
}

impl TransportOptions {
    /// Options of a run's flow stage from the case's `[flow]` block: x and y use
    /// `boundary_xy`, z (between the plates) `boundary_z`.
    pub fn from_flow_case(flow: &crate::case::Flow, threads: usize) -> Self {
        TransportOptions {
            axes: flow.directions.clone(),
            boundary: [flow.boundary_xy, flow.boundary_xy, flow.boundary_z],
            viscosity_pa_s: flow.viscosity_pa_s,
            density_kg_m3: flow.density_kg_m3,
            reynolds: flow.reynolds,
            reservoir_voxels: flow.reservoir_voxels,
            threads: threads.max(1),
            ..TransportOptions::default()
        }
    }
}

/// Transport properties of `grid` in every direction of `opts.axes`.
pub fn transport_image(
    grid: &VoxelGrid,
    opts: &TransportOptions,
    solver: &dyn FlowSolver,
    factor: Option<FactorFn<'_>>,
) -> crate::Result<TransportReport> {
    let mut directions = BTreeMap::new();
    for (&axis, fluid) in opts.axes.iter().zip(percolating_masks(grid, opts)) {
        let per_axis = TransportOptions {
            workdir: opts.workdir.as_ref().map(|w| w.join(axis.name())),
            ..opts.clone()
        };
        let (t, _) = transport_direction_on(grid, &fluid, axis, &per_axis, solver, factor)?;
        directions.insert(axis.name().to_string(), t);
    }
    Ok(TransportReport {
        shape: grid.shape,
        voxel_size_m: grid.voxel_size_m,
        porosity: grid.porosity(),
        directions,
    })
}

/// Periodicity used for a solve along `axis`: lateral sides periodic, the flow
/// axis periodic only for a periodic drive.
pub fn solve_periodicity(axis: Axis, boundary: BoundaryKind) -> [bool; 3] {
    let mut p = [true; 3];
    p[axis.index()] = boundary == BoundaryKind::Periodic;
    p
}

/// The percolating pore masks of `grid` along each axis of `opts.axes` (in that order), as
/// [`transport_direction`] finds them: one flood fill per distinct solve periodicity
/// ([`crate::pore::connected_fluid_axes`]), so all-periodic directions share one.
pub fn percolating_masks(grid: &VoxelGrid, opts: &TransportOptions) -> Vec<Vec<bool>> {
    let periodicity = |a: Axis| solve_periodicity(a, opts.boundary[a.index()]);
    let mut masks: Vec<Option<Vec<bool>>> = vec![None; opts.axes.len()];
    for (i, &axis) in opts.axes.iter().enumerate() {
        if masks[i].is_some() {
            continue;
        }
        let p = periodicity(axis);
        let group: Vec<usize> = (i..opts.axes.len())
            .filter(|&j| masks[j].is_none() && periodicity(opts.axes[j]) == p)
            .collect();
        let axes: Vec<Axis> = group.iter().map(|&j| opts.axes[j]).collect();
        let found = crate::pore::connected_fluid_axes(grid, &axes, p);
        for (j, m) in group.into_iter().zip(found) {
            masks[j] = Some(m);
        }
    }
    masks.into_iter().flatten().collect()
}

/// One direction: the transport record and the solved field (None when nothing
/// percolates). `opts.workdir` is this direction's item directory.
pub fn transport_direction(
    grid: &VoxelGrid,
    axis: Axis,
    opts: &TransportOptions,
    solver: &dyn FlowSolver,
    factor: Option<FactorFn<'_>>,
) -> crate::Result<(DirectionTransport, Option<FlowField>)> {
    let periodic = solve_periodicity(axis, opts.boundary[axis.index()]);
    let fluid = crate::pore::connected_fluid(grid, axis, periodic);
    transport_direction_on(grid, &fluid, axis, opts, solver, factor)
}

/// [`transport_direction`] on the given percolating mask `fluid` of `grid` along `axis`
/// (from [`percolating_masks`] or [`crate::pore::connected_fluid`]).
pub fn transport_direction_on(
    grid: &VoxelGrid,
    fluid: &[bool],
    axis: Axis,
    opts: &TransportOptions,
    solver: &dyn FlowSolver,
    factor: Option<FactorFn<'_>>,
) -> crate::Result<(DirectionTransport, Option<FlowField>)> {
    let boundary = opts.boundary[axis.index()];
    let n_fluid = fluid.iter().filter(|v| **v).count();
    let connected = if grid.is_empty() {
        0.0
    } else {
        n_fluid as f64 / grid.len() as f64
    };
    let mut extra = BTreeMap::new();
    extra.insert("boundary".to_string(), json!(boundary));
    extra.insert("velocity".to_string(), json!("superficial"));
    if n_fluid == 0 {
        extra.insert(
            "note".to_string(),
            json!(format!(
                "no pore path percolates along {axis}: permeability 0, no solve"
            )),
        );
        let t = DirectionTransport {
            connected_porosity: 0.0,
            permeability_m2: 0.0,
            tortuosity_streamline: None,
            tortuosity_hydraulic: None,
            tortuosity_factor: None,
            solver: solver.name().to_string(),
            cells: 0,
            iterations: 0,
            converged: true,
            wall_s: 0.0,
            bulk: None,
            extra,
        };
        return Ok((t, None));
    }
    let request = FlowRequest {
        grid,
        fluid,
        direction: axis,
        boundary,
        reservoir_voxels: opts.reservoir_voxels,
        viscosity_pa_s: opts.viscosity_pa_s,
        density_kg_m3: opts.density_kg_m3,
        reynolds: opts.reynolds,
        workdir: opts.workdir.clone(),
        log_dir: opts.log_dir.clone(),
        threads: opts.threads.max(1),
    };
    let (field, info) = solver.solve(&request)?;
    let k = darcy(&field);
    let th = hydraulic_tortuosity(&field);
    check_physical(&request, k, th)?;
    let tr = tracer::streamline_tortuosity(&field, &opts.tracer);
    let finite = |v: f64| v.is_finite().then_some(v);
    extra.insert("tortuosity_streamline_std".into(), json!(finite(tr.std)));
    extra.insert("streamline_seeds".into(), json!(tr.seeds));
    extra.insert(
        "streamline_stalled_fraction".into(),
        json!(tr.stalled_fraction),
    );
    if tr.mean.is_finite() && th.is_finite() {
        extra.insert(
            "tortuosity_relative_difference".into(),
            json!((tr.mean - th) / th),
        );
    }
    extra.insert("final_residual".into(), json!(info.final_residual));
    extra.insert("solver_version".into(), json!(info.version));
    for (key, v) in &info.extra {
        extra.insert(format!("solver_{key}"), v.clone());
    }
    let mut tau_f = None;
    if let Some(f) = factor {
        // TauFactor's convention: every pore voxel of the image, so ε is the image's pore
        // fraction (closed pores and dead ends carry no flux but count in ε).
        let pore: Vec<bool> = grid.solid.iter().map(|s| !s).collect();
        let (tau, iters, conv) = f(grid, &pore, axis)?;
        tau_f = finite(tau);
        extra.insert("tortuosity_factor_iterations".into(), json!(iters));
        extra.insert("tortuosity_factor_converged".into(), json!(conv));
    }
    let t = DirectionTransport {
        connected_porosity: connected,
        permeability_m2: k,
        tortuosity_streamline: finite(tr.mean),
        tortuosity_hydraulic: finite(th),
        tortuosity_factor: tau_f,
        solver: info.solver.clone(),
        cells: info.cells,
        iterations: info.iterations,
        converged: info.converged,
        wall_s: info.wall_s,
        bulk: None,
        extra,
    };
    Ok((t, Some(field)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_from_the_case_flow_block() {
        let flow = crate::case::Flow::default();
        let o = TransportOptions::from_flow_case(&flow, 2);
        assert_eq!(o.boundary[2], flow.boundary_z);
        assert_eq!(o.boundary[0], flow.boundary_xy);
        assert_eq!(o.reynolds, flow.reynolds);
        assert_eq!(o.axes, flow.directions);
        assert_eq!(o.threads, 2);
    }

    #[test]
    fn periodicity_of_a_solve() {
        assert_eq!(
            solve_periodicity(Axis::Z, BoundaryKind::InletOutlet),
            [true, true, false]
        );
        assert_eq!(
            solve_periodicity(Axis::X, BoundaryKind::Periodic),
            [true; 3]
        );
    }
}
