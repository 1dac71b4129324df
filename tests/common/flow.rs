//! Inputs shared by the flow tests: the Zick & Homsy simple cubic array image and
//! a native flow request with the project's test fluid.

use calsim::model::{Axis, BoundaryKind, FlowRequest, VoxelGrid};
use std::f64::consts::PI;

/// Test fluid: an electrolyte-like viscosity (Pa s) and density (kg/m³).
pub const MU: f64 = 3.2e-3;
pub const RHO: f64 = 1300.0;

/// One sphere of solid fraction `c` centred in an N³ periodic cell of voxel size `h`
/// (the simple cubic array of Zick & Homsy 1982), a voxel solid when its centre is
/// inside; returns the grid and the sphere radius in m. The centre is at N·h/2.
pub fn sc_array(n: usize, c: f64, h: f64) -> (VoxelGrid, f64) {
    let a = (3.0 * c / (4.0 * PI)).cbrt() * n as f64;
    let mut g = VoxelGrid::new_pore([n, n, n], h);
    let m = n as f64 / 2.0;
    for idx in 0..g.len() {
        let [i, j, k] = g.coords(idx);
        let d2 = (i as f64 + 0.5 - m).powi(2)
            + (j as f64 + 0.5 - m).powi(2)
            + (k as f64 + 0.5 - m).powi(2);
        g.solid[idx] = d2 <= a * a;
    }
    (g, a * h)
}

/// A creeping-flow request (Re 1e-3, 4 reservoir layers, no work directory).
pub fn request<'a>(
    grid: &'a VoxelGrid,
    fluid: &'a [bool],
    dir: Axis,
    bc: BoundaryKind,
    threads: usize,
) -> FlowRequest<'a> {
    FlowRequest {
        grid,
        fluid,
        direction: dir,
        boundary: bc,
        reservoir_voxels: 4,
        viscosity_pa_s: MU,
        density_kg_m3: RHO,
        reynolds: 1e-3,
        workdir: None,
        log_dir: None,
        threads,
    }
}
