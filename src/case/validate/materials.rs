//! `[materials]`: the particle and the two plates.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::{Case, Material};

/// `[materials]`: the particle, the top plate, the bottom plate.
pub(super) fn check_materials(c: &mut Checker, case: &Case) {
    check_material(c, "materials.particle", &case.materials.particle);
    check_material(c, "materials.top_plate", &case.materials.top_plate);
    check_material(c, "materials.bottom_plate", &case.materials.bottom_plate);
}

/// One material's elastic and frictional constants, named under `prefix`.
fn check_material(c: &mut Checker, prefix: &str, m: &Material) {
    c.positive(
        &format!("{prefix}.density_kg_m3"),
        m.density_kg_m3,
        1e5,
        " kg/m³",
    );
    c.positive(
        &format!("{prefix}.youngs_modulus_pa"),
        m.youngs_modulus_pa,
        1e13,
        " Pa",
    );
    let nu = m.poisson_ratio;
    if !(0.0..0.5).contains(&nu) {
        c.error(
            &format!("{prefix}.poisson_ratio"),
            fmt_num(nu),
            "must be in [0, 0.5)",
        );
    }
    c.range(
        &format!("{prefix}.restitution"),
        m.restitution,
        0.0,
        1.0,
        false,
        "",
    );
    c.range(
        &format!("{prefix}.friction"),
        m.friction,
        0.0,
        10.0,
        true,
        "",
    );
    c.range(
        &format!("{prefix}.rolling_friction"),
        m.rolling_friction,
        0.0,
        10.0,
        true,
        "",
    );
}
