//! Calendering: the top plate starts on the settled bed top (H0 above the bottom
//! plate) and moves down at constant speed; the snapshot at degree p is taken when
//! the plate is exactly at `bottom + (1 − p/100)·H0` (the last step before a target
//! is shortened to land on it). The top-plate force is sampled into the pressure
//! history; the packing's pressure is its mean over the last 1 % strain before the
//! snapshot ([`super::pressure::degree_pressure`]), and the inertial number `I = γ̇ d √(ρ/P)` is computed per snapshot with
//! γ̇ = v / h (plate speed over the current gap), d the volume-equivalent mean
//! diameter, ρ the (scaled) particle density and P the mean top pressure over the
//! last quarter of the travel since the previous snapshot. I > 1e-3 is flagged:
//! the compaction is then not quasi-static.

use super::output::{packing, DemPhase, DemProgress, PressureSample};
use super::params::DemParams;
use super::system::System;
use crate::model::Packing;

/// Threshold above which the inertial number is reported as a warning.
pub const QUASI_STATIC_LIMIT: f64 = 1e-3;

/// What calendering produced.
#[derive(Debug, Clone, Default)]
pub struct CalenderRun {
    pub packings: Vec<Packing>,
    pub history: Vec<PressureSample>,
    pub inertial_number: Vec<Option<f64>>,
    pub bonds_broken: Vec<u64>,
    pub steps: u64,
    pub bed_height_m: f64,
    pub warnings: Vec<String>,
}

/// Calender the bed in `sys` through `params.degrees_pct`.
pub fn calender(
    sys: &mut System,
    params: &DemParams,
    progress: &mut dyn FnMut(DemProgress),
) -> CalenderRun {
    let mut run = CalenderRun::default();
    let bottom = sys.plates.bottom_z;
    let h0 = sys.bed_top() - bottom;
    run.bed_height_m = h0;
    let v = params.effective_plate_speed_m_s();
    sys.gravity = params.gravity_m_s2;
    sys.plates.top_z = bottom + h0;
    sys.plates.top_vz = -v;
    sys.invalidate();
    let box_z = h0 * 1.5;
    let area = sys.pbox.side * sys.pbox.side;
    let bonds = params.bonds.enabled;
    let d_mean = mean_diameter(sys);
    let max_deg = params.degrees_pct.last().copied().unwrap_or(0.0);
    let total_steps = (h0 * max_deg / 100.0 / (v * sys.dt)).ceil().max(1.0);
    let every = ((total_steps / params.pressure_samples.max(1) as f64).ceil() as u64).max(1);
    let start = sys.steps;
    let mut window_start = 0usize;
    for &deg in &params.degrees_pct {
        let target = bottom + (1.0 - deg / 100.0) * h0;
        let travel_start = sys.plates.top_z;
        if sys.steps == start && sys.plates.top_z > target {
            // F(t) with the plate where it is before it moves: the first half kick must
            // not see the plate one step on (it did: a full step of the first plate
            // contact's force instead of a half, 0.13 m/s on the top clump of the 6c
            // bed). In compat mode the forces of LIGGGHTS' first calendering step.
            if params.liggghts_compat {
                sys.liggghts_run_start();
            } else {
                sys.ensure_forces();
            }
        }
        while sys.plates.top_z > target {
            sys.plates.top_z = (sys.plates.top_z - v * sys.dt).max(target);
            sys.step();
            let n = sys.steps - start;
            if n % every == 0 || sys.plates.top_z == target {
                let gap = sys.plates.top_z - bottom;
                run.history.push(PressureSample {
                    time_s: sys.time,
                    strain: (h0 - gap) / h0,
                    top_z_m: sys.plates.top_z,
                    top_force_n: sys.top_force,
                    top_pressure_pa: sys.top_force / area,
                });
            }
            if n % 2000 == 0 {
                let reached = (h0 - (sys.plates.top_z - bottom)) / h0 * 100.0;
                progress(DemProgress {
                    phase: DemPhase::Calender,
                    degree_reached_pct: reached,
                    fraction: (reached / max_deg.max(1e-12)).min(1.0),
                    step: sys.steps,
                });
            }
        }
        // Inertial number from the mean pressure over the last quarter of this travel.
        let quarter = travel_start - 0.25 * (travel_start - target);
        let recent: Vec<f64> = run.history[window_start..]
            .iter()
            .filter(|s| s.top_z_m <= quarter)
            .map(|s| s.top_pressure_pa)
            .collect();
        window_start = run.history.len();
        let inertial = if deg == 0.0 || recent.is_empty() {
            None
        } else {
            let p = recent.iter().sum::<f64>() / recent.len() as f64;
            let gamma_dot = v / (target - bottom);
            let i = if p > 0.0 {
                gamma_dot * d_mean * (sys.density / p).sqrt()
            } else {
                f64::INFINITY
            };
            if i > QUASI_STATIC_LIMIT {
                run.warnings.push(format!(
                    "inertial number {i:.2e} at {deg} % exceeds {QUASI_STATIC_LIMIT:.0e}: not quasi-static; lower dem speed_scale"
                ));
            }
            Some(i)
        };
        run.inertial_number.push(inertial);
        run.bonds_broken.push(sys.bonds.broken());
        let mut pk = packing(sys, deg, box_z, bonds);
        if let Some(p) = super::pressure::degree_pressure(
            run.history.iter().map(|s| (s.strain, s.top_pressure_pa)),
            deg,
        ) {
            pk.top_pressure_pa = p;
        }
        run.packings.push(pk);
    }
    run.steps = sys.steps - start;
    progress(DemProgress {
        phase: DemPhase::Done,
        degree_reached_pct: max_deg,
        fraction: 1.0,
        step: sys.steps,
    });
    run
}

/// Volume-equivalent mean diameter of the bodies.
fn mean_diameter(sys: &System) -> f64 {
    let b = &sys.bodies;
    let n = b.n_bodies().max(1) as f64;
    (0..b.n_bodies())
        .map(|k| 2.0 * (b.mass[k] / sys.density * 3.0 / (4.0 * std::f64::consts::PI)).cbrt())
        .sum::<f64>()
        / n
}
