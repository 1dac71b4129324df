//! `[crossval]`: the tolerances of the native / external cross-validation.

use super::checker::Checker;
use crate::case::schema::Case;

/// `[crossval]`: each tolerance positive and bounded.
pub(super) fn check_crossval(c: &mut Checker, case: &Case) {
    let x = &case.crossval;
    c.positive("crossval.porosity_abs", x.porosity_abs, 1.0, "");
    c.positive("crossval.pressure_rel", x.pressure_rel, 10.0, "");
    c.positive("crossval.inclination_deg", x.inclination_deg, 90.0, " °");
    c.positive("crossval.permeability_rel", x.permeability_rel, 10.0, "");
    c.positive("crossval.tortuosity_rel", x.tortuosity_rel, 10.0, "");
}
