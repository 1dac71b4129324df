//! `[flow]`: the flow directions and the physical ranges of the flow solve.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// `[flow]`: directions (non-empty, no repeats), fluid and solver ranges, creeping flow.
pub(super) fn check_flow(c: &mut Checker, case: &Case) {
    let f = &case.flow;
    if f.directions.is_empty() {
        c.error(
            "flow.directions",
            "[]",
            "needs at least one of \"x\", \"y\", \"z\"",
        );
    }
    for (i, a) in f.directions.iter().enumerate() {
        if f.directions[..i].contains(a) {
            c.error(
                &format!("flow.directions[{i}]"),
                format!("\"{a}\""),
                "is listed twice",
            );
        }
    }
    // Beyond these the SI scaling of the flow solve over- or underflows.
    use crate::model::physical_range::{DENSITY_KG_M3, REYNOLDS, VISCOSITY_PA_S};
    for (field, v, r) in [
        ("flow.viscosity_pa_s", f.viscosity_pa_s, VISCOSITY_PA_S),
        ("flow.density_kg_m3", f.density_kg_m3, DENSITY_KG_M3),
        ("flow.reynolds", f.reynolds, REYNOLDS),
    ] {
        c.range(field, v, r.lo, r.hi, true, r.unit);
    }
    if f.reynolds > 0.1 && f.reynolds <= 10.0 {
        c.warn("flow.reynolds", fmt_num(f.reynolds), "above 0.1 the flow is no longer creeping; Darcy permeability assumes Stokes flow (seed: 0.001)");
    }
    c.range(
        "flow.reservoir_voxels",
        f.reservoir_voxels as f64,
        1.0,
        64.0,
        true,
        "",
    );
    c.positive("flow.target_rel_error", f.target_rel_error, 1.0, "");
}
