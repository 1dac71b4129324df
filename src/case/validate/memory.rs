//! The degree-0 pore grid a case asks for, estimated and checked against memory.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;
use crate::model::memory::{
    check_grid_voxels, physical_memory_bytes, GridTooLarge, FLOW_BYTES_PER_VOXEL, MAX_GRID_VOXELS,
};

/// Voxels of the degree-0 pore grid: side/h across, the settled bed height over h along z,
/// the height estimated from the particles' solid volume at 45 % porosity (a loose random
/// packing; the demo's 30 spheres give 31.7 µm for a measured ≈ 30 µm). `None` when the
/// inputs are not valid numbers (their own errors say so).
fn estimated_voxels(case: &Case) -> Option<f64> {
    let h = case.pore.voxel_size_um * 1e-6;
    let side = case.domain.side_um * 1e-6;
    let solid = case.particles.total_volume_m3(case.seed);
    // At least one layer of the largest particle: a few particles in a wide box still
    // make a bed one particle tall.
    let layer = case.particles.max_diameter_m() * case.particles.aspect_ratio.max(1.0);
    let height = (solid / (0.55 * side * side)).max(layer);
    let voxels = (side / h).powi(2) * (height / h);
    (voxels.is_finite() && voxels > 0.0).then_some(voxels)
}

/// Estimated peak memory of one native flow solve of `case`, bytes (the estimate
/// the memory check of a case uses); `None` when the case's numbers do not allow one.
pub fn estimated_flow_memory_bytes(case: &Case) -> Option<f64> {
    estimated_voxels(case).map(|v| v * FLOW_BYTES_PER_VOXEL)
}

/// The degree-0 grid of `case` checked against this machine's memory: `None` when it fits,
/// when the inputs are not valid numbers, or when the memory cannot be read.
/// `calsim run` refuses a case that fails this before its first stage.
pub fn grid_exceeds_this_machine(case: &Case) -> Option<GridTooLarge> {
    voxels_exceed_this_machine(estimated_voxels(case)?, case.pore.voxel_size_um)
}

/// `voxels` at voxel size `voxel_um` against this machine's memory: `None` when they fit or
/// the memory cannot be read.
fn voxels_exceed_this_machine(voxels: f64, voxel_um: f64) -> Option<GridTooLarge> {
    let total = physical_memory_bytes()? as f64;
    check_grid_voxels(voxels, voxel_um, total).err()
}

/// `pore.voxel_size_um`: the estimated grid against any machine (error) and this one (warning).
pub(super) fn check_grid_memory(c: &mut Checker, case: &Case) {
    let v = case.pore.voxel_size_um;
    // Only on an otherwise valid case: the estimate samples the particle set. Beyond any
    // machine's memory is an error; beyond this one's a warning (the run may go elsewhere;
    // `calsim run` refuses it on a machine it does not fit). One estimate serves both.
    let valid_so_far = !c.has_errors();
    if let Some(voxels) = valid_so_far.then(|| estimated_voxels(case)).flatten() {
        let any_machine = MAX_GRID_VOXELS * FLOW_BYTES_PER_VOXEL;
        if let Err(e) = check_grid_voxels(voxels, v, any_machine) {
            c.error(
                "pore.voxel_size_um",
                fmt_num(v),
                e.describe("the largest grid calsim accepts,"),
            );
        } else if let Some(e) = voxels_exceed_this_machine(voxels, v) {
            c.warn(
                "pore.voxel_size_um",
                fmt_num(v),
                e.describe("this machine's"),
            );
        }
    }
}
