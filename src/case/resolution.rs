//! How fine a voxel the bulk permeability needs.
//!
//! The bulk permeability of a sphere bed converges with the number of voxels per particle
//! diameter N as `K(N) = K∞ (1 + C N^-p)`; C and p per wall treatment (staircase voxel walls,
//! or sub-voxel walls on the analytic surfaces) were fitted to the convergence study of
//! `docs/bulk.md`. [`predicted_rel_error`] is that model, [`voxel_for_target`] inverts it, and
//! [`voxel_warning`] is the warning `prepare` prints when a case's voxel is unlikely to meet
//! its `[flow] target_rel_error`. The run itself measures the error (a companion solve on a
//! grid twice as coarse); this is only the forecast.

use super::{Case, Shape};

/// `(C, p)` of the convergence model, per wall treatment.
fn model(subvoxel: bool) -> (f64, f64) {
    if subvoxel {
        (SUBVOXEL_C, SUBVOXEL_P)
    } else {
        (STAIRCASE_C, STAIRCASE_P)
    }
}

const STAIRCASE_C: f64 = 1.9;
const STAIRCASE_P: f64 = 1.0;
const SUBVOXEL_C: f64 = 6.5;
const SUBVOXEL_P: f64 = 2.0;

/// Predicted relative error of the bulk permeability at `voxels_per_diameter`.
pub fn predicted_rel_error(voxels_per_diameter: f64, subvoxel: bool) -> f64 {
    let (c, p) = model(subvoxel);
    c * voxels_per_diameter.powf(-p)
}

/// The voxels per diameter at which [`predicted_rel_error`] equals `target`.
pub fn voxels_per_diameter_for(target: f64, subvoxel: bool) -> f64 {
    let (c, p) = model(subvoxel);
    (c / target).powf(1.0 / p)
}

/// The particle diameter the resolution is counted in (µm): the Sauter mean diameter; for
/// ellipsoids the diameter of the sphere of equal volume.
pub fn particle_diameter_um(case: &Case) -> f64 {
    let d32 = case.particles.sauter_mean_diameter_m(case.seed) * 1e6;
    match case.particles.shape {
        Shape::Sphere => d32,
        Shape::Ellipsoid => d32 * case.particles.aspect_ratio.cbrt(),
    }
}

/// The voxel edge (µm) that meets `target` for the case's particles and wall treatment.
pub fn voxel_for_target(case: &Case, target: f64) -> f64 {
    particle_diameter_um(case) / voxels_per_diameter_for(target, case.flow.subvoxel)
}

/// The warning for a case whose voxel is unlikely to meet `[flow] target_rel_error`.
pub fn voxel_warning(case: &Case) -> Option<String> {
    let v = case.pore.voxel_size_um;
    let d = particle_diameter_um(case);
    let target = case.flow.target_rel_error;
    if !(v > 0.0 && d > 0.0 && target > 0.0 && target.is_finite()) {
        return None;
    }
    let n = d / v;
    let predicted = predicted_rel_error(n, case.flow.subvoxel);
    (predicted > target).then(|| {
        format!(
            "{:.1} voxels per particle diameter ({:.2} µm): the bulk permeability is expected about {:.0} % from its resolved value with {} walls, above flow.target_rel_error = {}; use voxel_size_um ≤ {:.3}{} (docs/bulk.md)",
            n,
            d,
            100.0 * predicted,
            if case.flow.subvoxel { "sub-voxel" } else { "staircase" },
            target,
            voxel_for_target(case, target),
            if case.flow.subvoxel { "" } else { ", or [flow] subvoxel = true" }
        )
    })
}
