//! The case-file schema, version 1: serde types with the seed's defaults.
//!
//! Every struct denies unknown keys; every field has a default except the few
//! a case must state (`schema`, `name`, `[particles] shape/diameter_um/count`).
//! Lengths in µm where the field name ends in `_um`; everything else SI.
//! Defaults cite their source: "seed" is the paper the physics follows
//! (Sandooghdar et al., README.md; Table 1, sections 2.2–2.5).

use crate::model::Axis;
use serde::{Deserialize, Serialize};

/// The schema version this calsim reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole case file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Schema version; must be 1.
    pub schema: u32,
    /// Case name: letters, digits, `-`, `_`, `.`; names the default run directory.
    pub name: String,
    /// Random seed for particle insertion (same seed + engine → same numbers).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    pub particles: Particles,
    #[serde(default, rename = "box")]
    pub domain: Domain,
    #[serde(default)]
    pub calendering: Calendering,
    #[serde(default)]
    pub materials: Materials,
    #[serde(default)]
    pub contact: Contact,
    #[serde(default)]
    pub bonds: Bonds,
    #[serde(default)]
    pub dem: Dem,
    #[serde(default)]
    pub pore: Pore,
    #[serde(default)]
    pub flow: Flow,
    #[serde(default)]
    pub crossval: Crossval,
    #[serde(default)]
    pub cell: super::cell::CellCase,
}

fn default_seed() -> u64 {
    1
}

/// Particle shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Sphere,
    /// Prolate ellipsoid as a rigid multi-sphere clump (seed section 2.4, Fig. 4).
    Ellipsoid,
}

/// Particle size: one diameter, a uniform range, or a table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DiameterSpec {
    /// Monodisperse: every particle has this diameter (µm).
    Mono(f64),
    /// Polydisperse, diameters uniformly distributed by number in [min, max] µm.
    Range { min: f64, max: f64 },
    /// Polydisperse, a list of `[diameter_um, volume_fraction]` pairs
    /// (fractions by volume, as in the seed's Fig. 3d; normalised on use).
    Table(Vec<(f64, f64)>),
}

/// `[particles]`: the active-material particles (NMC622).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    pub shape: Shape,
    /// Sphere diameter, or the ellipsoid's short axis, in µm.
    pub diameter_um: DiameterSpec,
    /// Ellipsoid long axis / short axis (≥ 1; 1 for spheres). Seed: 1.5.
    #[serde(default = "one")]
    pub aspect_ratio: f64,
    /// Sub-spheres per ellipsoid clump (seed: 9); 1 for spheres.
    #[serde(default = "one_usize")]
    pub spheres_per_particle: usize,
    /// Number of particles (clumps count once).
    pub count: usize,
}

fn one() -> f64 {
    1.0
}
fn one_usize() -> usize {
    1
}

/// `[box]`: the simulation domain, periodic in x and y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Domain {
    /// Side of the square cross-section (x = y), µm. Seed: 50.
    pub side_um: f64,
    /// Height of the domain particles are inserted into, µm (0 = automatic:
    /// room for the particles at a loose 30 % solid fraction).
    pub height_um: f64,
}

impl Default for Domain {
    fn default() -> Self {
        Domain {
            side_um: 50.0,
            height_um: 0.0,
        }
    }
}

/// `[calendering]`: the moving top plate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Calendering {
    /// Compression degrees (% of the settled bed height) at which snapshots are
    /// taken, ascending; 0 is the settled, uncalendered bed. Seed: 0, 10, 20, 30.
    pub degrees_pct: Vec<f64>,
    /// Top-plate speed, m/s. Seed: 0.01.
    pub plate_speed_m_s: f64,
}

impl Default for Calendering {
    fn default() -> Self {
        Calendering {
            degrees_pct: vec![0.0, 10.0, 20.0, 30.0],
            plate_speed_m_s: 0.01,
        }
    }
}

/// Elastic and frictional properties of one material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub density_kg_m3: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    /// Coefficient of restitution against a particle.
    pub restitution: f64,
    /// Static (sliding) friction coefficient against a particle.
    pub friction: f64,
    /// Rolling friction coefficient against a particle.
    pub rolling_friction: f64,
}

/// `[materials]`: seed Table 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Materials {
    /// NMC622 active particles: ρ 4740 kg/m³, E 75 GPa, ν 0.25, e 0.25, μs 0.12, μr 0.01.
    pub particle: Material,
    /// Steel top plate: E 208 GPa, ρ 7900 kg/m³, ν 0.3 (contact e, μ as the particle's).
    pub top_plate: Material,
    /// Aluminium bottom plate (current collector): E 69 GPa, ρ 2700 kg/m³, ν 0.3.
    pub bottom_plate: Material,
}

impl Default for Materials {
    fn default() -> Self {
        let particle = Material {
            density_kg_m3: 4740.0,
            youngs_modulus_pa: 75e9,
            poisson_ratio: 0.25,
            restitution: 0.25,
            friction: 0.12,
            rolling_friction: 0.01,
        };
        Materials {
            top_plate: Material {
                density_kg_m3: 7900.0,
                youngs_modulus_pa: 208e9,
                poisson_ratio: 0.3,
                ..particle.clone()
            },
            bottom_plate: Material {
                density_kg_m3: 2700.0,
                youngs_modulus_pa: 69e9,
                poisson_ratio: 0.3,
                ..particle.clone()
            },
            particle,
        }
    }
}

/// `[contact]`: EEPA parameters the seed does not state (seed eq. 4–10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Contact {
    /// Contact plasticity ratio λp = 1 − k1/k2 (0 ≤ λp < 1). Default 0.4: the
    /// mid-range value used for compressible cohesive powders in the EEPA
    /// calibrations of Thakur et al. (Powder Technol. 2014) and adopted for NMC
    /// calendering DEM (Ge et al. / Zhang et al., seed refs. [10,14]).
    pub plasticity_ratio: f64,
    /// Non-linear index n of eq. 4. Seed: 1.5.
    pub overlap_exponent: f64,
    /// Exponent of the adhesive branch (k_adh δ^x). Default 1.5 (= n, Thakur et al. 2014).
    pub adhesion_exponent: f64,
    /// Constant pull-off force f0 of eq. 4 in N (≤ 0: attractive). Default 0
    /// (no constant adhesion; cohesion comes from the binder bonds).
    pub pull_off_force_n: f64,
    /// Surface energy Δγ (J/m²) setting the adhesive stiffness k_adh. Default 0.
    pub surface_energy_j_m2: f64,
    /// Tangential stiffness multiplier ξ of eq. 8. Seed: 0.4 (Mohajeri et al.).
    pub tangential_stiffness_multiplier: f64,
    /// Reproduce LIGGGHTS 3.8 `edinburgh` exactly (its damping uses k1 as a linear
    /// stiffness) instead of the seed's eq. 5; for like-for-like comparison.
    pub liggghts_compat: bool,
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            plasticity_ratio: 0.4,
            overlap_exponent: 1.5,
            adhesion_exponent: 1.5,
            pull_off_force_n: 0.0,
            surface_energy_j_m2: 0.0,
            tangential_stiffness_multiplier: 0.4,
            liggghts_compat: false,
        }
    }
}

/// `[bonds]`: Potyondy–Cundall binder bonds (seed eq. 11–16; native DEM only —
/// LIGGGHTS-PUBLIC 3.8 has no granular bond model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bonds {
    pub enabled: bool,
    /// Bond normal stiffness per area k_n,b, N/m³. Seed: 1e14.
    pub normal_stiffness_n_m3: f64,
    /// Bond tangential stiffness per area k_t,b, N/m³. Default: equal to the normal one.
    pub shear_stiffness_n_m3: f64,
    /// Bond normal strength σ_n,st, Pa. Seed: 1e8.
    pub normal_strength_pa: f64,
    /// Bond shear strength σ_t,st, Pa. Seed: 1e8.
    pub shear_strength_pa: f64,
    /// Bond radius over the smaller particle's radius (0 < r ≤ 1).
    pub radius_ratio: f64,
    /// Particles whose surfaces are closer than this at the end of settling get a bond, µm.
    pub formation_gap_um: f64,
}

impl Default for Bonds {
    fn default() -> Self {
        Bonds {
            enabled: true,
            normal_stiffness_n_m3: 1e14,
            shear_stiffness_n_m3: 1e14,
            normal_strength_pa: 1e8,
            shear_strength_pa: 1e8,
            radius_ratio: 0.5,
            formation_gap_um: 0.2,
        }
    }
}

/// DEM engine choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DemEngine {
    Native,
    Liggghts,
}

/// `[dem]`: numerics of the compaction stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dem {
    /// Engine used unless `calsim run --dem` says otherwise.
    pub engine: DemEngine,
    /// Time step, s (0 = automatic from the stiffest contact). Seed: 1e-10.
    pub timestep_s: f64,
    /// Simulated plate speed = `calendering.plate_speed_m_s` × this (quasi-static
    /// acceleration; the inertial number is reported per snapshot).
    pub speed_scale: f64,
    /// Mass scaling of the particles (1 = physical density).
    pub density_scale: f64,
    /// Gravity along −z, m/s².
    pub gravity_m_s2: f64,
    /// Settling ends when the mean kinetic energy per particle falls below this
    /// fraction of m·g·d (or after `max_settle_time_s`).
    pub settle_energy_ratio: f64,
    /// Upper bound on simulated settling time, s.
    pub max_settle_time_s: f64,
    /// Thermo / progress output interval, steps.
    pub output_every: u64,
}

impl Default for Dem {
    fn default() -> Self {
        Dem {
            engine: DemEngine::Native,
            timestep_s: 0.0,
            speed_scale: 10.0,
            density_scale: 1.0,
            gravity_m_s2: 9.81,
            settle_energy_ratio: 1e-6,
            max_settle_time_s: 2e-3,
            output_every: 1000,
        }
    }
}

/// `[pore]`: voxelisation of the pore space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Pore {
    /// Voxel edge, µm. A case file without it gets the voxel chosen from its particle
    /// diameter (`crate::case::resolution::default_voxel_um`, applied when the file is read);
    /// the value here is only the fallback when no diameter can be computed.
    pub voxel_size_um: f64,
    /// Bulk region: layers left out next to each plate, in particle diameters (Sauter mean;
    /// ellipsoids: the diameter of the sphere of equal volume). See `crate::pore::bulk`.
    pub bulk_margin_diameters: f64,
    /// Thinnest bulk region that gets bulk numbers, in particle diameters.
    pub bulk_min_thickness_diameters: f64,
}

impl Default for Pore {
    fn default() -> Self {
        let rule = crate::pore::bulk::BulkRule::default();
        Pore {
            voxel_size_um: 1.0,
            bulk_margin_diameters: rule.margin_diameters,
            bulk_min_thickness_diameters: rule.min_thickness_diameters,
        }
    }
}

impl Pore {
    /// The bulk rule of this block.
    pub fn bulk_rule(&self) -> crate::pore::bulk::BulkRule {
        crate::pore::bulk::BulkRule {
            margin_diameters: self.bulk_margin_diameters,
            min_thickness_diameters: self.bulk_min_thickness_diameters,
        }
    }
}

/// Flow engine choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FlowEngine {
    Native,
    Openfoam,
}

/// `[flow]`: pore-scale Stokes flow (seed section 2.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Flow {
    /// Engine used unless `calsim run --flow` says otherwise.
    pub engine: FlowEngine,
    /// Flow directions solved.
    pub directions: Vec<Axis>,
    /// Electrolyte dynamic viscosity, Pa·s. Seed: 3.2e-3.
    pub viscosity_pa_s: f64,
    /// Electrolyte density, kg/m³. Seed: 1300.
    pub density_kg_m3: f64,
    /// Reynolds number of the driving flow. Seed: 0.001.
    pub reynolds: f64,
    /// Boundary condition for flow along x and y: "periodic" or "inlet-outlet".
    pub boundary_xy: crate::model::BoundaryKind,
    /// Boundary condition for flow along z (between the plates): default "inlet-outlet".
    pub boundary_z: crate::model::BoundaryKind,
    /// Open voxel layers added at each end for inlet-outlet flow.
    pub reservoir_voxels: usize,
    /// Native engine only: no-slip walls at the analytic particle and plate surfaces of the
    /// degree's packing (sub-voxel, `crate::flow::subvoxel`) instead of on voxel faces. The
    /// OpenFOAM engine ignores it (staircase voxel mesh). On by default: at the default
    /// voxel the staircase walls overestimate the bulk permeability far beyond
    /// `target_rel_error` (docs/bulk.md, "Resolution").
    pub subvoxel: bool,
    /// Solve every flow item a second time on a grid twice as coarse and report the estimated
    /// relative error of the bulk permeability (Richardson extrapolation of the two).
    pub resolution_check: bool,
    /// Estimated relative error of the bulk permeability a result may carry and still be
    /// called resolved.
    pub target_rel_error: f64,
}

impl Default for Flow {
    fn default() -> Self {
        Flow {
            engine: FlowEngine::Native,
            directions: vec![Axis::X, Axis::Y, Axis::Z],
            viscosity_pa_s: 3.2e-3,
            density_kg_m3: 1300.0,
            reynolds: 1e-3,
            boundary_xy: crate::model::BoundaryKind::Periodic,
            boundary_z: crate::model::BoundaryKind::InletOutlet,
            reservoir_voxels: 4,
            subvoxel: true,
            resolution_check: true,
            target_rel_error: 0.05,
        }
    }
}

/// `[crossval]`: tolerances for `calsim crossval` (native vs external engine).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Crossval {
    /// Bed porosity at every degree, absolute.
    pub porosity_abs: f64,
    /// Top-plate pressure at the last degree, relative.
    pub pressure_rel: f64,
    /// Mean ellipsoid inclination, degrees.
    pub inclination_deg: f64,
    /// Permeability per direction, relative.
    pub permeability_rel: f64,
    /// Streamline tortuosity per direction, relative.
    pub tortuosity_rel: f64,
}

impl Default for Crossval {
    fn default() -> Self {
        Crossval {
            porosity_abs: 0.01,
            pressure_rel: 0.10,
            inclination_deg: 2.0,
            permeability_rel: 0.02,
            tortuosity_rel: 0.01,
        }
    }
}
