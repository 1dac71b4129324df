//! `[particles]`: the size distribution, the shape and the count.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::{Case, DiameterSpec, Particles, Shape};

/// `[particles]`: sizes, then shape, then count.
pub(super) fn check_particles(c: &mut Checker, case: &Case) {
    let p = &case.particles;
    check_diameters(c, p);
    check_shape(c, p);
    if !(1..=1_000_000).contains(&p.count) {
        c.error(
            "particles.count",
            p.count,
            "must be a positive integer (at most 1000000)",
        );
    }
}

/// `particles.diameter_um`: one size, a min/max range or a size table.
fn check_diameters(c: &mut Checker, p: &Particles) {
    match &p.diameter_um {
        DiameterSpec::Mono(d) => c.positive("particles.diameter_um", *d, 1000.0, " µm"),
        DiameterSpec::Range { min, max } => {
            c.positive("particles.diameter_um.min", *min, 1000.0, " µm");
            c.positive("particles.diameter_um.max", *max, 1000.0, " µm");
            if min >= max {
                c.error(
                    "particles.diameter_um",
                    format!("{{ min = {}, max = {} }}", fmt_num(*min), fmt_num(*max)),
                    "min must be smaller than max (use a single number for one size)",
                );
            }
        }
        DiameterSpec::Table(t) => check_size_table(c, t),
    }
}

/// `particles.diameter_um` as `[diameter_um, volume_fraction]` pairs.
fn check_size_table(c: &mut Checker, t: &[(f64, f64)]) {
    if t.is_empty() {
        c.error(
            "particles.diameter_um",
            "[]",
            "the size table is empty: give [diameter_um, volume_fraction] pairs",
        );
    }
    for (i, (d, f)) in t.iter().enumerate() {
        c.positive(&format!("particles.diameter_um[{i}]"), *d, 1000.0, " µm");
        c.range(
            &format!("particles.diameter_um[{i}]"),
            *f,
            0.0,
            1.0,
            true,
            " (volume fraction)",
        );
    }
    let sum: f64 = t.iter().map(|x| x.1).sum();
    if !t.is_empty() && sum <= 0.0 {
        c.error(
            "particles.diameter_um",
            "table",
            "volume fractions must not all be zero",
        );
    } else if !t.is_empty() && (sum - 1.0).abs() > 0.01 {
        // Normalised on use, but a sum far from 1 is more often a typo
        // than an intended relative weighting: say what will be used.
        c.warn(
            "particles.diameter_um",
            "table",
            format!(
                "the volume fractions sum to {}, not 1; they are used divided by that sum",
                fmt_num(sum)
            ),
        );
    }
}

/// `particles.aspect_ratio` and `particles.spheres_per_particle` for the shape.
fn check_shape(c: &mut Checker, p: &Particles) {
    match p.shape {
        Shape::Sphere => {
            if p.aspect_ratio != 1.0 {
                c.error(
                    "particles.aspect_ratio",
                    fmt_num(p.aspect_ratio),
                    "applies to ellipsoids only: set shape = \"ellipsoid\" or use 1 for spheres",
                );
            }
            if p.spheres_per_particle != 1 {
                c.error(
                    "particles.spheres_per_particle",
                    p.spheres_per_particle,
                    "must be 1 for spheres (multi-sphere clumps are for shape = \"ellipsoid\")",
                );
            }
        }
        Shape::Ellipsoid => {
            if p.aspect_ratio.is_nan() || p.aspect_ratio < 1.0 || p.aspect_ratio > 10.0 {
                c.error(
                    "particles.aspect_ratio",
                    fmt_num(p.aspect_ratio),
                    "must be in [1, 10] (long axis / short axis; the seed uses 1.5)",
                );
            }
            if !(2..=50).contains(&p.spheres_per_particle) {
                c.error(
                    "particles.spheres_per_particle",
                    p.spheres_per_particle,
                    "must be in [2, 50] for an ellipsoid: one sphere cannot carry an aspect ratio (the seed's ellipsoids use 9; use shape = \"sphere\" for spheres)",
                );
            }
        }
    }
}
