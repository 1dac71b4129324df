//! `[contact]`: the EEPA contact law (plasticity, exponents, adhesion, tangential stiffness).

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// `[contact]`: each constant of the contact law in its range.
pub(super) fn check_contact(c: &mut Checker, case: &Case) {
    let k = &case.contact;
    if !(0.0..1.0).contains(&k.plasticity_ratio) {
        c.error(
            "contact.plasticity_ratio",
            fmt_num(k.plasticity_ratio),
            "must be in [0, 1) (λp = 1 − k1/k2)",
        );
    }
    c.range(
        "contact.overlap_exponent",
        k.overlap_exponent,
        1.0,
        2.0,
        true,
        "",
    );
    c.range(
        "contact.adhesion_exponent",
        k.adhesion_exponent,
        1.0,
        2.0,
        true,
        "",
    );
    if k.pull_off_force_n.is_nan() || k.pull_off_force_n > 0.0 || k.pull_off_force_n < -1.0 {
        c.error(
            "contact.pull_off_force_n",
            fmt_num(k.pull_off_force_n),
            "must be in [-1, 0] N (negative = attractive)",
        );
    }
    c.range(
        "contact.surface_energy_j_m2",
        k.surface_energy_j_m2,
        0.0,
        100.0,
        true,
        " J/m²",
    );
    c.positive(
        "contact.tangential_stiffness_multiplier",
        k.tangential_stiffness_multiplier,
        2.0,
        "",
    );
}
