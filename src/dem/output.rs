//! What the engine returns: [`DemOutput`] (packings per degree, the top-plate
//! history, [`DemInfo`]) and what it reports while running ([`DemProgress`]); plus
//! the conversion of a [`System`] into the shared [`Packing`].

use serde::{Deserialize, Serialize};

use super::system::System;
use crate::model::{Body, Packing, Sphere};

/// One top-plate sample (a row of `RUNDIR/dem/pressure.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PressureSample {
    pub time_s: f64,
    /// (H0 − h) / H0 with h the current plate gap.
    pub strain: f64,
    pub top_z_m: f64,
    pub top_force_n: f64,
    pub top_pressure_pa: f64,
}

/// Engine information for `RUNDIR/dem/dem.json`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DemInfo {
    pub engine: String,
    /// Total time steps (settling + calendering).
    pub steps: u64,
    pub settle_steps: u64,
    pub calender_steps: u64,
    pub timestep_s: f64,
    /// Plate speed used (after speed scaling), m/s.
    pub plate_speed_m_s: f64,
    pub density_scale: f64,
    /// Gravity while calendering, m/s² (the case's `dem.gravity_m_s2`).
    #[serde(default)]
    pub gravity_m_s2: f64,
    /// Settling gravity over calendering gravity (settling is accelerated; 0 in records
    /// written before this field existed).
    #[serde(default)]
    pub settle_gravity_scale: f64,
    /// Contact flavour: "seed" or "liggghts_compat".
    pub contact_flavour: String,
    pub bonds_formed: u64,
    /// Broken bonds so far, per snapshot (same order as the packings).
    pub bonds_broken: Vec<u64>,
    /// Inertial number I = γ̇ d √(ρ/P) per snapshot (None at degree 0: no load yet).
    pub inertial_number: Vec<Option<f64>>,
    /// Settled bed height H0, m.
    pub bed_height_m: f64,
    /// Largest body speed while settling (the impact speed of the fall under the
    /// settling gravity), m/s; None when the bed was handed over already settled.
    #[serde(default)]
    pub settle_max_speed_m_s: Option<f64>,
    /// Volume error of the clump layout, when the particles are clumps.
    pub clump_volume_error: Option<f64>,
    pub neighbour_builds: u64,
    pub warnings: Vec<String>,
    pub notes: Vec<String>,
    pub wall_s: f64,
    /// Sphere-steps per second of wall time (all threads).
    pub sphere_steps_per_s: f64,
}

/// Result of a native DEM run.
#[derive(Debug, Clone, PartialEq)]
pub struct DemOutput {
    pub packings: Vec<Packing>,
    pub pressure_history: Vec<PressureSample>,
    pub info: DemInfo,
}

/// Phase of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DemPhase {
    Insert,
    Settle,
    Bond,
    Calender,
    Done,
}

/// Progress report (the caller turns it into a bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemProgress {
    pub phase: DemPhase,
    /// Calendering degree reached so far, percent.
    pub degree_reached_pct: f64,
    /// Fraction of the current phase done, 0–1 (settling: an estimate).
    pub fraction: f64,
    pub step: u64,
}

/// Snapshot of `sys` as a shared [`Packing`].
pub fn packing(sys: &System, degree_pct: f64, box_z: f64, bonds: bool) -> Packing {
    let b = &sys.bodies;
    let mut body_index = vec![None; b.n_bodies()];
    let mut bodies = Vec::new();
    for (k, index) in body_index.iter_mut().enumerate() {
        if b.clump[k] {
            *index = Some(bodies.len());
            bodies.push(Body {
                id: k as u64 + 1,
                centre_m: b.pos[k],
                quaternion: b.quat[k],
                velocity_m_s: b.vel[k],
                angular_velocity_rad_s: b.omega[k],
                semi_axes_m: b.semi_axes[k],
            });
        }
    }
    let spheres = (0..b.n_atoms())
        .map(|a| {
            let k = b.abody[a] as usize;
            Sphere {
                id: a as u64 + 1,
                body: body_index[k],
                radius_m: b.arad[a],
                position_m: b.apos[a],
                velocity_m_s: super::vec3::add(b.vel[k], super::vec3::cross(b.omega[k], b.aarm[a])),
            }
        })
        .collect();
    let area = sys.pbox.side * sys.pbox.side;
    Packing {
        degree_pct,
        engine: "native".into(),
        box_m: [sys.pbox.side, sys.pbox.side, box_z],
        bottom_z_m: sys.plates.bottom_z,
        top_z_m: sys.plates.top_z,
        time_s: sys.time,
        top_force_n: sys.top_force,
        top_pressure_pa: sys.top_force / area,
        bonds_intact: bonds.then(|| sys.bonds.intact()),
        bonds_broken: bonds.then(|| sys.bonds.broken()),
        spheres,
        bodies,
    }
}
