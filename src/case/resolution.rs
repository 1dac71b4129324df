//! How fine a voxel the bulk permeability needs.
//!
//! The bulk permeability of a sphere bed converges with the number of voxels per particle
//! diameter N as `K(N) = K∞ (1 + C N^-p)`; C and p per wall treatment (staircase voxel walls,
//! or sub-voxel walls on the analytic surfaces) were fitted to the convergence study of
//! `docs/bulk.md`. [`predicted_rel_error`] is that model, [`voxel_for_target`] inverts it,
//! [`default_voxel_um`] is the voxel a case gets when it sets none, and [`voxel_warning`] is
//! the warning `prepare` prints when a case's voxel is unlikely to meet its
//! `[flow] target_rel_error`. The run itself measures the error (a companion solve on a
//! grid twice as coarse); this is only the forecast.

use super::{Case, Shape};

/// `(C, p)` of the convergence model, per wall treatment, for a bed compressed by
/// `degree_pct`: sub-voxel C is interpolated linearly between the settled and the 30 % bed
/// (held beyond 30 %); the staircase model was measured on the settled bed only.
fn model(subvoxel: bool, degree_pct: f64) -> (f64, f64) {
    if subvoxel {
        let s = (degree_pct / 30.0).clamp(0.0, 1.0);
        (
            SUBVOXEL_C_SETTLED + s * (SUBVOXEL_C_30 - SUBVOXEL_C_SETTLED),
            SUBVOXEL_P,
        )
    } else {
        (STAIRCASE_C, STAIRCASE_P)
    }
}

// Fitted to the convergence study of docs/bulk.md ("Resolution"). Staircase: the demo bed at
// 0 % (first order). Sub-voxel: the settled beds are within about 1 % from 8 voxels per
// diameter on (C bounds them); at 30 % the compressed bed's throats close on coarse grids and
// the demo bed, the slowest measured, sets C. Order 2 makes the flow stage's Richardson
// estimate an upper bound of the error on every measured 30 % series (their apparent orders
// are 2.1–4).
const STAIRCASE_C: f64 = 1.9;
const STAIRCASE_P: f64 = 1.0;
const SUBVOXEL_C_SETTLED: f64 = 2.0;
const SUBVOXEL_C_30: f64 = 21.0;
const SUBVOXEL_P: f64 = 2.0;

/// Order of convergence of the bulk permeability with the voxel edge, per wall treatment
/// (`docs/bulk.md`): the order of the forecast model, and the order the flow stage's
/// Richardson estimate (a companion solve at twice the voxel edge) uses.
pub fn convergence_order(subvoxel: bool) -> f64 {
    model(subvoxel, 0.0).1
}

/// Predicted relative error of the bulk permeability at `voxels_per_diameter` for a bed
/// compressed by `degree_pct`.
pub fn predicted_rel_error(voxels_per_diameter: f64, subvoxel: bool, degree_pct: f64) -> f64 {
    let (c, p) = model(subvoxel, degree_pct);
    c * voxels_per_diameter.powf(-p)
}

/// The voxels per diameter at which [`predicted_rel_error`] equals `target`.
pub fn voxels_per_diameter_for(target: f64, subvoxel: bool, degree_pct: f64) -> f64 {
    let (c, p) = model(subvoxel, degree_pct);
    (c / target).powf(1.0 / p)
}

/// The case's most compressed degree (%), which needs the finest voxel.
fn max_degree_pct(case: &Case) -> f64 {
    case.calendering
        .degrees_pct
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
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

/// The voxel edge (µm) that meets `target` at every degree of the case.
pub fn voxel_for_target(case: &Case, target: f64) -> f64 {
    particle_diameter_um(case)
        / voxels_per_diameter_for(target, case.flow.subvoxel, max_degree_pct(case))
}

/// Voxels per particle diameter of the default voxel (`[pore] voxel_size_um` not set), with
/// the default sub-voxel walls. Chosen from the convergence study of `docs/bulk.md`.
pub const DEFAULT_VOXELS_PER_DIAMETER: f64 = 16.0;

/// The default voxel edge (µm) of a case: its particle diameter ([`particle_diameter_um`])
/// over [`DEFAULT_VOXELS_PER_DIAMETER`], rounded down to three significant digits (so the
/// resolved case file reads `0.833`, not `0.8333333333333334`). `None` when the particles give
/// no finite positive diameter (validation reports that).
pub fn default_voxel_um(case: &Case) -> Option<f64> {
    let v = particle_diameter_um(case) / DEFAULT_VOXELS_PER_DIAMETER;
    if !(v.is_finite() && v > 0.0) {
        return None;
    }
    let scale = 10f64.powi(2 - v.log10().floor() as i32);
    // The 1e-9 keeps an exact quotient such as 6 / 12 = 0.5 from rounding down to 0.499.
    let rounded = (v * scale * (1.0 + 1e-9)).floor() / scale;
    Some(rounded)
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
    let degree = max_degree_pct(case);
    let predicted = predicted_rel_error(n, case.flow.subvoxel, degree);
    (predicted > target).then(|| {
        format!(
            "{:.1} voxels per particle diameter ({:.2} µm): at {} % the bulk permeability is expected about {:.0} % from its resolved value with {} walls, above flow.target_rel_error = {}; use voxel_size_um ≤ {:.3}{} (docs/bulk.md)",
            n,
            d,
            super::validate::fmt_num(degree),
            100.0 * predicted,
            if case.flow.subvoxel { "sub-voxel" } else { "staircase" },
            target,
            voxel_for_target(case, target),
            if case.flow.subvoxel { "" } else { ", or [flow] subvoxel = true" }
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn case_with(particles: &str, pore: &str) -> Case {
        let text =
            format!("schema = 1\nname = \"t\"\n[particles]\n{particles}\ncount = 10\n{pore}");
        crate::case::parse_case(&text, Path::new("t.toml"))
            .unwrap()
            .case
    }

    #[test]
    fn a_case_without_a_voxel_gets_its_diameter_over_the_default_count() {
        let case = case_with("shape = \"sphere\"\ndiameter_um = 6", "");
        assert_eq!(case.pore.voxel_size_um, 0.375);
        let case = case_with("shape = \"sphere\"\ndiameter_um = 7", "");
        assert_eq!(case.pore.voxel_size_um, 0.437);
        assert!(7.0 / case.pore.voxel_size_um >= DEFAULT_VOXELS_PER_DIAMETER);
        assert!(case.flow.subvoxel);
        // Settled beds converge fast; the 30 % bed is forecast short of the 5 % target.
        assert!(predicted_rel_error(16.0, true, 0.0) < 0.01);
        assert!(predicted_rel_error(16.0, true, 30.0) > 0.05);
        assert!(voxel_warning(&case).is_some());
        let settled = case_with(
            "shape = \"sphere\"\ndiameter_um = 7",
            "[calendering]\ndegrees_pct = [0]",
        );
        assert!(voxel_warning(&settled).is_none());
        // Ellipsoids count in the equal-volume diameter.
        let e = case_with(
            "shape = \"ellipsoid\"\ndiameter_um = 6\naspect_ratio = 1.5\nspheres_per_particle = 9",
            "",
        );
        let n = particle_diameter_um(&e) / e.pore.voxel_size_um;
        assert!((DEFAULT_VOXELS_PER_DIAMETER..DEFAULT_VOXELS_PER_DIAMETER * 1.01).contains(&n));
    }

    #[test]
    fn a_voxel_the_case_sets_is_kept() {
        let case = case_with(
            "shape = \"sphere\"\ndiameter_um = 10",
            "[pore]\nvoxel_size_um = 1.25",
        );
        assert_eq!(case.pore.voxel_size_um, 1.25);
    }
}
