//! `[bonds]`: binder bond stiffness, strength, radius and formation gap.

use super::checker::Checker;
use crate::case::schema::Case;

/// `[bonds]`: each bond constant in its range.
pub(super) fn check_bonds(c: &mut Checker, case: &Case) {
    let b = &case.bonds;
    c.positive(
        "bonds.normal_stiffness_n_m3",
        b.normal_stiffness_n_m3,
        1e20,
        " N/m³",
    );
    c.positive(
        "bonds.shear_stiffness_n_m3",
        b.shear_stiffness_n_m3,
        1e20,
        " N/m³",
    );
    c.positive(
        "bonds.normal_strength_pa",
        b.normal_strength_pa,
        1e12,
        " Pa",
    );
    c.positive("bonds.shear_strength_pa", b.shear_strength_pa, 1e12, " Pa");
    c.positive("bonds.radius_ratio", b.radius_ratio, 1.0, "");
    c.range(
        "bonds.formation_gap_um",
        b.formation_gap_um,
        0.0,
        100.0,
        true,
        " µm",
    );
}
