//! [`DemEstimate`]: how tall the settled bed of a case will be and how much work its native
//! DEM run is, known before it starts — for `calsim prepare`'s warning on a case that would
//! run for hours, and for the ETA of the DEM progress bar.
//!
//! The bed height is the particles' solid volume over the box section at 45 % porosity (a
//! loose random packing). The steps are the settling time — about twice the free fall of the
//! inserted column under the settling gravity, at most `dem.max_settle_time_s` — plus the top
//! plate's travel to the deepest degree at the engine's plate speed, over the time
//! step the native engine chooses ([`crate::dem::timestep::choose`]). The wall time is the
//! sphere-steps over the native engine's throughput ([`NATIVE_SPHERE_STEPS_PER_S`]).
//! docs/performance.md ("DEM throughput") compares the estimate with the demo's run.

use crate::case::{Case, Shape};
use crate::dem::DemParams;
use crate::model::ClumpLayout;

/// Sphere-steps per second of the native DEM on one core of the reference machine
/// (docs/performance.md, "DEM throughput"); an estimate's wall time scales with it.
pub const NATIVE_SPHERE_STEPS_PER_S: f64 = 9.5e5;

/// Estimated wall time above which `calsim prepare` warns (s).
pub const LONG_DEM_S: f64 = 600.0;

/// A settled bed taller than this many box sides is a column rather than a bed (the seed's
/// beds are about as tall as wide): `calsim prepare` says so.
pub const COLUMN_ASPECT: f64 = 10.0;

/// What the native DEM run of a case will take (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemEstimate {
    /// Settled bed height, m.
    pub bed_height_m: f64,
    /// Time step of the native engine, s.
    pub timestep_s: f64,
    /// Steps of settling and of calendering.
    pub settle_steps: f64,
    pub calender_steps: f64,
    /// Spheres in the system (clumps count their sub-spheres).
    pub spheres: f64,
    /// Estimated wall time at [`NATIVE_SPHERE_STEPS_PER_S`], s.
    pub wall_s: f64,
}

impl DemEstimate {
    /// The estimate for a validated case; `None` when its numbers give none (a clump layout
    /// the engine would refuse, a non-finite result).
    pub fn of_case(case: &Case) -> Option<DemEstimate> {
        let params = DemParams::from_case(case);
        let p = &case.particles;
        let d_min = p.min_diameter_m();
        let rho = params.effective_density_kg_m3();
        let (r_min, m_min, spheres_per_body, clumps) = match p.shape {
            Shape::Sphere => {
                let r = 0.5 * d_min;
                (
                    r,
                    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
                    1,
                    false,
                )
            }
            Shape::Ellipsoid => {
                let l =
                    ClumpLayout::ellipsoid(d_min, p.aspect_ratio, p.spheres_per_particle).ok()?;
                let r = l.min_radius_m();
                (
                    r,
                    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
                    p.spheres_per_particle,
                    true,
                )
            }
        };
        let dt = crate::dem::timestep::choose(&params, r_min, m_min, clumps);
        let side = case.domain.side_um * 1e-6;
        let solid = p.total_volume_m3(case.seed);
        let bed = solid / (0.55 * side * side);
        // The engine inserts the bodies at 20 % solid fraction of their bounding spheres;
        // spheres' volume stands in for those here.
        let column = solid / (0.2 * side * side);
        let g = params.gravity_m_s2 * params.settle_gravity_scale;
        let fall = if g > 0.0 {
            (2.0 * column / g).sqrt()
        } else {
            f64::INFINITY
        };
        let settle_s = (2.0 * fall).min(params.settle_max_time_s);
        let deepest = case
            .calendering
            .degrees_pct
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let calender_s = deepest / 100.0 * bed / params.effective_plate_speed_m_s();
        let spheres = (p.count * spheres_per_body) as f64;
        let settle_steps = settle_s / dt;
        let calender_steps = calender_s / dt;
        let wall_s = (settle_steps + calender_steps) * spheres / NATIVE_SPHERE_STEPS_PER_S;
        let e = DemEstimate {
            bed_height_m: bed,
            timestep_s: dt,
            settle_steps,
            calender_steps,
            spheres,
            wall_s,
        };
        (wall_s.is_finite() && bed.is_finite()).then_some(e)
    }

    /// Steps in all.
    pub fn steps(&self) -> f64 {
        self.settle_steps + self.calender_steps
    }

    /// Warnings for `calsim prepare`: a bed that is a column, a run of more than
    /// [`LONG_DEM_S`]. Each names `particles.count` and the numbers.
    pub fn warnings(&self, case: &Case, file: &std::path::Path) -> Vec<String> {
        let mut out = Vec::new();
        let side = case.domain.side_um * 1e-6;
        let count = case.particles.count;
        if self.bed_height_m > COLUMN_ASPECT * side {
            out.push(format!(
                "warning: {}: particles.count = {count}: the settled bed would be about {} tall in a {} µm box ({:.0} box sides): a column, not a bed; lower particles.count or widen box.side_um",
                file.display(),
                format_length(self.bed_height_m),
                crate::case::validate::fmt_num(case.domain.side_um),
                self.bed_height_m / side
            ));
        }
        if self.wall_s > LONG_DEM_S {
            out.push(format!(
                "warning: {}: particles.count = {count}: the native DEM would take about {:.1e} steps of {:.2e} s for {:.0} spheres, about {} on one core; lower particles.count, or run it where it may take that long",
                file.display(),
                self.steps(),
                self.timestep_s,
                self.spheres,
                format_duration(self.wall_s)
            ));
        }
        out
    }
}

/// `3.9 m`, `120 µm`, `4.2 mm`.
fn format_length(m: f64) -> String {
    if m >= 1.0 {
        format!("{m:.1} m")
    } else if m >= 1e-3 {
        format!("{:.1} mm", m * 1e3)
    } else {
        format!("{:.0} µm", m * 1e6)
    }
}

/// `45 s`, `12 min`, `3.5 h`, `41 days`.
pub fn format_duration(s: f64) -> String {
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.0} days", s / 86_400.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The demo's estimate is within a factor of two of its measured run
    /// (docs/performance.md, "DEM throughput").
    #[test]
    fn the_demo_estimate_is_near_its_run() {
        let case = crate::case::presets::preset_case("demo").unwrap();
        let e = DemEstimate::of_case(&case).unwrap();
        assert!((e.timestep_s / 1.054e-9 - 1.0).abs() < 0.05, "{e:?}");
        assert!((e.bed_height_m / 90.1e-6 - 1.0).abs() < 0.2, "{e:?}");
        let ratio = e.steps() / 355_691.0;
        assert!((0.5..2.0).contains(&ratio), "{e:?} ratio {ratio}");
        assert!(e.warnings(&case, std::path::Path::new("c.toml")).is_empty());
    }

    #[test]
    fn a_million_particles_warn_about_the_column_and_the_time() {
        let mut case = crate::case::presets::preset_case("demo").unwrap();
        case.particles.count = 1_000_000;
        let e = DemEstimate::of_case(&case).unwrap();
        assert!(e.bed_height_m > 1.0, "{e:?}");
        let w = e.warnings(&case, std::path::Path::new("c.toml")).join("\n");
        assert!(w.contains("a column, not a bed"), "{w}");
        assert!(w.contains("the native DEM would take about"), "{w}");
    }
}
