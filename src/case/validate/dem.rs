//! `[dem]`: the DEM step, scales and settling, and the timestep against the Rayleigh time.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// A timestep above this fraction of the Rayleigh time is doubtful: the stable
/// step measured with LIGGGHTS 3.8 for NMC622 (E = 75 GPa) is 1e-10 s at 10 µm
/// and 5e-11 s at 6 µm, i.e. 1.2–1.5 % of the Rayleigh time.
pub const RAYLEIGH_FRACTION: f64 = 0.015;

/// Rayleigh time of the smallest particle, s: π R √(ρ/G) / (0.1631 ν + 0.8766).
pub fn rayleigh_time_s(case: &Case) -> f64 {
    let m = &case.materials.particle;
    let r = 0.5 * case.particles.min_diameter_m();
    let g = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
    std::f64::consts::PI * r * (m.density_kg_m3 / g).sqrt() / (0.1631 * m.poisson_ratio + 0.8766)
}

/// `[dem]`: ranges, then the timestep against the smallest particle's Rayleigh time.
pub(super) fn check_dem(c: &mut Checker, case: &Case) {
    let d = &case.dem;
    c.range(
        "dem.timestep_s",
        d.timestep_s,
        0.0,
        1e-6,
        true,
        " s (0 = automatic)",
    );
    c.range("dem.speed_scale", d.speed_scale, 0.0, 1e5, false, "");
    c.range("dem.density_scale", d.density_scale, 0.0, 1e6, false, "");
    c.range("dem.gravity_m_s2", d.gravity_m_s2, 0.0, 1e6, true, " m/s²");
    c.range(
        "dem.settle_energy_ratio",
        d.settle_energy_ratio,
        0.0,
        1.0,
        false,
        "",
    );
    c.range(
        "dem.max_settle_time_s",
        d.max_settle_time_s,
        0.0,
        10.0,
        false,
        " s",
    );
    if d.output_every == 0 {
        c.error("dem.output_every", 0, "must be a positive number of steps");
    }
    check_timestep_stability(c, case);
}

/// `dem.timestep_s` (when set) within [`RAYLEIGH_FRACTION`] of the Rayleigh time.
fn check_timestep_stability(c: &mut Checker, case: &Case) {
    let d = &case.dem;
    let p = &case.particles;
    if d.timestep_s > 0.0 && p.min_diameter_m() > 0.0 {
        let tr = rayleigh_time_s(case);
        if d.timestep_s > RAYLEIGH_FRACTION * tr {
            c.warn(
                "dem.timestep_s",
                fmt_num(d.timestep_s),
                format!(
                    "above {:.1} % of the Rayleigh time ({} s) of the smallest particle: LIGGGHTS `edinburgh` runs (and native ones with `liggghts_compat`) were measured unstable there; use ≤ {} s, or 0 for each engine's automatic step",
                    RAYLEIGH_FRACTION * 100.0,
                    fmt_num(tr),
                    fmt_num(RAYLEIGH_FRACTION * tr)
                ),
            );
        }
    }
}
