//! `[box]`: the periodic box against the particles it must hold.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// Largest solid fraction a random packing reaches (random close packing of spheres).
pub const RANDOM_CLOSE_PACKING: f64 = 0.64;

/// `[box]`: side, side against the particles, height, particles against the height.
pub(super) fn check_box(c: &mut Checker, case: &Case) {
    c.range(
        "box.side_um",
        case.domain.side_um,
        0.0,
        10_000.0,
        false,
        " µm",
    );
    check_side_holds_particles(c, case);
    c.range(
        "box.height_um",
        case.domain.height_um,
        0.0,
        100_000.0,
        true,
        " µm (0 = automatic)",
    );
    check_particles_fit_height(c, case);
}

/// Largest dimension of one particle, m: the largest diameter times the aspect ratio.
fn largest_particle_dimension_m(case: &Case) -> f64 {
    let p = &case.particles;
    p.max_diameter_m() * p.aspect_ratio.max(1.0)
}

/// `box.side_um` against the largest particle and its periodic images.
fn check_side_holds_particles(c: &mut Checker, case: &Case) {
    let side_m = case.domain.side_um * 1e-6;
    let dmax = largest_particle_dimension_m(case);
    if side_m > 0.0 && dmax >= side_m {
        c.error(
            "box.side_um",
            fmt_num(case.domain.side_um),
            format!(
                "must exceed the largest particle dimension ({} µm)",
                fmt_num(dmax * 1e6)
            ),
        );
    }
    // The native DEM's neighbour search needs the box to hold two of the longest particle
    // plus its skin, or a particle meets its own periodic image (LIGGGHTS needs two).
    let periodic_min = 2.0 * dmax * (1.0 + crate::dem::DemParams::default().skin_ratio);
    if side_m > dmax && side_m < periodic_min {
        c.error(
            "box.side_um",
            fmt_num(case.domain.side_um),
            format!(
                "must be at least {} µm: twice the largest particle dimension ({} µm) plus the {} % neighbour skin, so that no particle touches its own periodic image; raise box.side_um or use smaller particles",
                fmt_num((periodic_min * 1e6 * 1000.0).ceil() / 1000.0),
                fmt_num(dmax * 1e6),
                fmt_num(crate::dem::DemParams::default().skin_ratio * 100.0)
            ),
        );
    }
}

/// `particles.count`: the particles' volume within a fixed `box.height_um`.
fn check_particles_fit_height(c: &mut Checker, case: &Case) {
    let p = &case.particles;
    let side_m = case.domain.side_um * 1e-6;
    if case.domain.height_um > 0.0 && side_m > 0.0 && p.count >= 1 {
        let solid = p.total_volume_m3(case.seed);
        let room = side_m * side_m * case.domain.height_um * 1e-6;
        let fraction = solid / room;
        if fraction > RANDOM_CLOSE_PACKING {
            c.error(
                "particles.count",
                p.count,
                format!(
                    "particles cannot fit the box: their volume is {:.0} % of the {}×{}×{} µm domain, above random close packing (64 %); lower the count or raise box.height_um (0 = automatic)",
                    fraction * 100.0,
                    fmt_num(case.domain.side_um),
                    fmt_num(case.domain.side_um),
                    fmt_num(case.domain.height_um)
                ),
            );
        }
    }
}
