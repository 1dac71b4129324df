//! `[pore]`: the voxel against the box and the particles, and the bulk window.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// `[pore]`: voxel range and resolution, bulk window, the resolution forecast.
pub(super) fn check_pore(c: &mut Checker, case: &Case) {
    let p = &case.particles;
    let v = case.pore.voxel_size_um;
    c.range(
        "pore.voxel_size_um",
        v,
        0.0,
        case.domain.side_um.max(0.0) / 4.0,
        false,
        " µm (at most a quarter of box.side_um)",
    );
    let dmin_um = p.min_diameter_m() * 1e6;
    if v > 0.0 && dmin_um > 0.0 && v > dmin_um / 8.0 {
        c.warn(
            "pore.voxel_size_um",
            fmt_num(v),
            format!(
                "coarser than 1/8 of the smallest particle diameter ({} µm): porosity and permeability will be under-resolved",
                fmt_num(dmin_um / 8.0)
            ),
        );
    }

    c.range(
        "pore.bulk_margin_diameters",
        case.pore.bulk_margin_diameters,
        0.0,
        5.0,
        true,
        " particle diameters",
    );
    c.range(
        "pore.bulk_min_thickness_diameters",
        case.pore.bulk_min_thickness_diameters,
        0.5,
        20.0,
        true,
        " particle diameters",
    );
    if let Some(w) = crate::case::resolution::voxel_warning(case) {
        c.warn("pore.voxel_size_um", fmt_num(v), w);
    }
}
