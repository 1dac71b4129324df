//! [`DemParams`]: everything the native engine needs, with the seed's values as defaults.
//!
//! Materials are the seed's Table 1 (NMC-622 particles, steel top plate,
//! aluminium bottom plate). The EEPA extras (plasticity ratio, pull-off force,
//! adhesive stiffness) and the bond radius / formation gap are not given in the
//! seed; their defaults are stated on each field. Lengths are SI metres here
//! (the case file's µm fields are converted in [`DemParams::from_case`]).

// `!(x > 0.0)` is deliberate: it rejects NaN as well as out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::{Error, Result};

/// An elastic material (Table 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub density_kg_m3: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

impl Material {
    /// NMC-622 active particle (Table 1).
    pub const NMC622: Material = Material {
        density_kg_m3: 4740.0,
        youngs_modulus_pa: 75e9,
        poisson_ratio: 0.25,
    };
    /// Steel top plate (Table 1).
    pub const STEEL: Material = Material {
        density_kg_m3: 7900.0,
        youngs_modulus_pa: 208e9,
        poisson_ratio: 0.3,
    };
    /// Aluminium bottom plate (Table 1).
    pub const ALUMINIUM: Material = Material {
        density_kg_m3: 2700.0,
        youngs_modulus_pa: 69e9,
        poisson_ratio: 0.3,
    };

    /// Shear modulus E / (2(1+ν)).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Interaction coefficients (Table 1) and the EEPA extras (seed eq. 4–10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Coefficient of restitution e (Table 1: 0.25); enters eq. 5 and 9.
    pub restitution: f64,
    /// Static (sliding) friction μ of eq. 10 (Table 1: 0.12).
    pub friction: f64,
    /// Rolling friction μ_r (Table 1: 0.01).
    pub rolling_friction: f64,
    /// Non-linear index n of eq. 4 (seed: 1.5).
    pub exponent: f64,
    /// Adhesion branch exponent (EDEM's χ; the seed writes δⁿ, so default n = 1.5).
    pub adhesion_exponent: f64,
    /// Contact plasticity ratio λ_p = 1 − k1/k2 (not in the seed; default 0.4, the case schema's).
    pub plasticity_ratio: f64,
    /// Constant pull-off force f0 of eq. 4, newtons (not in the seed; default 0).
    pub f0_n: f64,
    /// Adhesive stiffness k_adh as a multiple of k1 (not in the seed; default 0).
    pub adhesion_stiffness_ratio: f64,
    /// Tangential stiffness multiplier ξ of eq. 8 (seed: 0.4).
    pub tangential_multiplier: f64,
    /// Surface energy Δγ, J/m² (LIGGGHTS' `gamma_surf`); the native engine supports only 0.
    pub surface_energy_j_m2: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            restitution: 0.25,
            friction: 0.12,
            rolling_friction: 0.01,
            exponent: 1.5,
            adhesion_exponent: 1.5,
            plasticity_ratio: 0.4,
            f0_n: 0.0,
            adhesion_stiffness_ratio: 0.0,
            tangential_multiplier: 0.4,
            surface_energy_j_m2: 0.0,
        }
    }
}

/// Restitution and friction of one kind of contact (Table 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interaction {
    pub restitution: f64,
    pub friction: f64,
    pub rolling_friction: f64,
}

impl Interaction {
    /// Table 1: e 0.25, μs 0.12, μr 0.01.
    pub const SEED: Interaction = Interaction {
        restitution: 0.25,
        friction: 0.12,
        rolling_friction: 0.01,
    };
}

impl ContactParams {
    /// These coefficients with the restitution and friction of `i`.
    pub fn with(&self, i: &Interaction) -> ContactParams {
        ContactParams {
            restitution: i.restitution,
            friction: i.friction,
            rolling_friction: i.rolling_friction,
            ..*self
        }
    }
}

/// Potyondy–Cundall binder bonds (seed eq. 11–16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondParams {
    pub enabled: bool,
    /// Normal stiffness per area k_n,b, N/m³ (seed: 1e14).
    pub normal_stiffness_n_m3: f64,
    /// Tangential stiffness per area k_t,b, N/m³ (seed gives one k_b: default equal to the normal one).
    pub shear_stiffness_n_m3: f64,
    /// Normal strength σ_n,st, Pa (seed: 1e8).
    pub normal_strength_pa: f64,
    /// Shear strength σ_t,st, Pa (seed: 1e8).
    pub shear_strength_pa: f64,
    /// Bond radius R_b as a fraction of the smaller sphere radius (not in the seed; default 0.5).
    pub radius_ratio: f64,
    /// Bonds form between spheres of different particles whose surface gap is below
    /// this at the end of settling, m (not in the seed; default 0.2 µm, the case schema's).
    pub formation_gap_m: f64,
}

impl Default for BondParams {
    fn default() -> Self {
        BondParams {
            enabled: true,
            normal_stiffness_n_m3: 1e14,
            shear_stiffness_n_m3: 1e14,
            normal_strength_pa: 1e8,
            shear_strength_pa: 1e8,
            radius_ratio: 0.5,
            formation_gap_m: 0.2e-6,
        }
    }
}

/// Particle shape: sphere, or an ellipsoid built of `spheres` sub-spheres
/// ([`crate::model::ClumpLayout::ellipsoid`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Sphere,
    Ellipsoid { aspect_ratio: f64, spheres: usize },
}

/// The particle set (seed section 2.4).
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleSpec {
    pub shape: Shape,
    /// (diameter in m — sphere diameter or ellipsoid short axis —, number fraction) pairs;
    /// one pair with fraction 1 for a monodisperse set.
    pub sizes: Vec<(f64, f64)>,
    pub count: usize,
    /// Optional explicit diameters (m) in insertion order, one per particle, each equal
    /// to one of `sizes` (from [`crate::case::Particles::sample_diameters`], so both
    /// engines insert the same list). Empty: drawn from `sizes` with the seed.
    pub diameters: Vec<f64>,
}

/// Everything the native DEM engine needs.
#[derive(Debug, Clone, PartialEq)]
pub struct DemParams {
    pub particles: ParticleSpec,
    /// Side of the square periodic x/y cross-section, m (seed: 50 µm).
    pub box_side_m: f64,
    pub particle: Material,
    pub top_plate: Material,
    pub bottom_plate: Material,
    /// Particle–particle interaction and EEPA extras.
    pub contact: ContactParams,
    /// Restitution and friction of particle–top-plate contacts (default: the particle's).
    pub top_plate_interaction: Interaction,
    /// Restitution and friction of particle–bottom-plate contacts.
    pub bottom_plate_interaction: Interaction,
    pub bonds: BondParams,
    /// Height of the insertion column above the bottom plate, m (`None`: automatic).
    pub insert_height_m: Option<f64>,
    /// Calendering degrees (percent of the settled bed height), ascending; 0 is the settled bed.
    pub degrees_pct: Vec<f64>,
    /// Physical top-plate speed, m/s (seed: 0.01).
    pub plate_speed_m_s: f64,
    /// Quasi-static acceleration: the plate moves at `plate_speed_m_s · speed_scale`.
    pub speed_scale: f64,
    /// Quasi-static acceleration: particle density × this (time step grows with its square root).
    pub density_scale: f64,
    /// Fixed time step, s; `None` = `timestep_safety` × the Rayleigh time step (see `timestep.rs`).
    pub timestep_s: Option<f64>,
    /// Fraction of the critical (Rayleigh) time step used when `timestep_s` is `None`.
    pub timestep_safety: f64,
    /// Gravity during calendering, m/s² (downwards).
    pub gravity_m_s2: f64,
    /// Gravity during settling, as a multiple of `gravity_m_s2`: micron particles fall
    /// 50 µm in ~3 ms real time (2·10⁶ steps); a larger settling gravity packs the same bed
    /// in far fewer steps (the weight stays negligible against contact forces).
    pub settle_gravity_scale: f64,
    /// Settling ends when the mean kinetic energy per body falls below this fraction
    /// of m·g_settle·d (the case's `dem.settle_energy_ratio`) ...
    pub settle_energy_ratio: f64,
    /// ... or at this simulated time (with a warning), s.
    pub settle_max_time_s: f64,
    pub seed: u64,
    /// Reproduce LIGGGHTS 3.8 `edinburgh` + `tangential history` + `rolling_friction epsd2`
    /// exactly (see `contact/`), instead of the seed's equations.
    pub liggghts_compat: bool,
    /// Verlet skin as a fraction of the smallest sphere radius.
    pub skin_ratio: f64,
    /// Use the rayon force loop from this many spheres up (results do not depend on it).
    pub parallel_min_atoms: usize,
    /// Top-plate force samples in the pressure history (approximately).
    pub pressure_samples: usize,
}

impl Default for DemParams {
    /// The seed's `sphere-10um` set (137 spheres of 10 µm in a 50 µm box).
    fn default() -> Self {
        DemParams {
            particles: ParticleSpec {
                shape: Shape::Sphere,
                sizes: vec![(10e-6, 1.0)],
                count: 137,
                diameters: Vec::new(),
            },
            box_side_m: 50e-6,
            particle: Material::NMC622,
            top_plate: Material::STEEL,
            bottom_plate: Material::ALUMINIUM,
            contact: ContactParams::default(),
            top_plate_interaction: Interaction::SEED,
            bottom_plate_interaction: Interaction::SEED,
            bonds: BondParams::default(),
            insert_height_m: None,
            degrees_pct: vec![0.0, 10.0, 20.0, 30.0],
            plate_speed_m_s: 0.01,
            speed_scale: DEFAULT_SPEED_SCALE,
            density_scale: 1.0,
            timestep_s: None,
            timestep_safety: 0.2,
            gravity_m_s2: 9.81,
            settle_gravity_scale: DEFAULT_SETTLE_GRAVITY_SCALE,
            settle_energy_ratio: 1e-6,
            settle_max_time_s: 2e-3,
            seed: 1,
            liggghts_compat: false,
            skin_ratio: 0.1,
            parallel_min_atoms: 400,
            pressure_samples: 2000,
        }
    }
}

/// Default plate-speed multiplier (see `docs/dem.md` for the speed study).
pub const DEFAULT_SPEED_SCALE: f64 = 10.0;
/// Default settling-gravity multiplier.
pub const DEFAULT_SETTLE_GRAVITY_SCALE: f64 = 1e4;

impl DemParams {
    /// The plate speed the engine uses, m/s.
    pub fn effective_plate_speed_m_s(&self) -> f64 {
        self.plate_speed_m_s * self.speed_scale
    }

    /// Particle density the engine uses (after density scaling), kg/m³.
    pub fn effective_density_kg_m3(&self) -> f64 {
        self.particle.density_kg_m3 * self.density_scale
    }

    /// Largest sphere diameter of the set (ellipsoid: short axis).
    pub fn max_diameter_m(&self) -> f64 {
        self.particles.sizes.iter().map(|s| s.0).fold(0.0, f64::max)
    }

    /// Check every field; the error names the field and its allowed range.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: String| Err(Error::stage("dem", format!("{field}: {msg}")));
        let p = &self.particles;
        if p.count == 0 {
            return bad("particles.count", "must be at least 1".into());
        }
        if p.sizes.is_empty() {
            return bad("particles.diameter_um", "no diameters given".into());
        }
        for &(d, f) in &p.sizes {
            if !(d > 0.0 && d.is_finite()) {
                return bad(
                    "particles.diameter_um",
                    format!("diameter {d} m must be > 0"),
                );
            }
            if !(f >= 0.0 && f.is_finite()) {
                return bad(
                    "particles.diameter_um",
                    format!("fraction {f} must be >= 0"),
                );
            }
        }
        if p.sizes.iter().map(|s| s.1).sum::<f64>() <= 0.0 {
            return bad("particles.diameter_um", "fractions sum to 0".into());
        }
        if let Shape::Ellipsoid {
            aspect_ratio,
            spheres,
        } = p.shape
        {
            if !(aspect_ratio >= 1.0 && aspect_ratio.is_finite()) {
                return bad(
                    "particles.aspect_ratio",
                    format!("{aspect_ratio} must be >= 1"),
                );
            }
            if spheres == 0 {
                return bad("particles.spheres_per_particle", "must be >= 1".into());
            }
        }
        let longest = match p.shape {
            Shape::Sphere => self.max_diameter_m(),
            Shape::Ellipsoid { aspect_ratio, .. } => self.max_diameter_m() * aspect_ratio,
        };
        if !(self.box_side_m >= 2.0 * longest * (1.0 + self.skin_ratio)) {
            return bad(
                "box.side_um",
                format!(
                    "{:.3} µm is too small: periodic contacts need at least twice the longest particle ({:.3} µm)",
                    self.box_side_m * 1e6,
                    2.0 * longest * (1.0 + self.skin_ratio) * 1e6
                ),
            );
        }
        for (name, m) in [
            ("materials.particle", &self.particle),
            ("materials.top_plate", &self.top_plate),
            ("materials.bottom_plate", &self.bottom_plate),
        ] {
            if !(m.density_kg_m3 > 0.0
                && m.youngs_modulus_pa > 0.0
                && m.poisson_ratio > -1.0
                && m.poisson_ratio < 0.5)
            {
                return bad(
                    name,
                    "density and E must be > 0, Poisson ratio in (-1, 0.5)".into(),
                );
            }
        }
        let c = &self.contact;
        if !(c.restitution > 0.0 && c.restitution <= 1.0) {
            return bad(
                "contact.restitution",
                format!("{} must be in (0, 1]", c.restitution),
            );
        }
        if !(c.friction >= 0.0 && c.rolling_friction >= 0.0) {
            return bad(
                "contact.friction",
                "friction coefficients must be >= 0".into(),
            );
        }
        if !(c.plasticity_ratio >= 0.0 && c.plasticity_ratio < 1.0) {
            return bad(
                "contact.plasticity_ratio",
                format!("{} must be in [0, 1)", c.plasticity_ratio),
            );
        }
        if !(c.exponent >= 1.0 && c.adhesion_exponent >= 1.0) {
            return bad("contact.exponent", "exponents must be >= 1".into());
        }
        if !(c.adhesion_stiffness_ratio >= 0.0 && c.f0_n.is_finite()) {
            return bad("contact.adhesion_stiffness_ratio", "must be >= 0".into());
        }
        if c.surface_energy_j_m2 != 0.0 {
            return bad(
                "contact.surface_energy_j_m2",
                "the native engine models adhesion with k_adh and f0 only; set it to 0".into(),
            );
        }
        if !(c.tangential_multiplier > 0.0) {
            return bad("contact.tangential_multiplier", "must be > 0".into());
        }
        let b = &self.bonds;
        if b.enabled
            && !(b.normal_stiffness_n_m3 > 0.0
                && b.shear_stiffness_n_m3 > 0.0
                && b.normal_strength_pa > 0.0
                && b.shear_strength_pa > 0.0
                && b.radius_ratio > 0.0
                && b.formation_gap_m >= 0.0)
        {
            return bad(
                "bonds",
                "stiffnesses, strengths and radius must be > 0".into(),
            );
        }
        if self.degrees_pct.is_empty()
            || self.degrees_pct.iter().any(|d| !(*d >= 0.0 && *d < 100.0))
            || self.degrees_pct.windows(2).any(|w| w[1] <= w[0])
        {
            return bad(
                "calendering.degrees_pct",
                "ascending values in [0, 100)".into(),
            );
        }
        if !(self.plate_speed_m_s > 0.0 && self.speed_scale > 0.0 && self.density_scale > 0.0) {
            return bad(
                "calendering.plate_speed_m_s",
                "speed and scales must be > 0".into(),
            );
        }
        if let Some(dt) = self.timestep_s {
            if !(dt > 0.0 && dt.is_finite()) {
                return bad("dem.timestep_s", format!("{dt} must be > 0"));
            }
        }
        if !(self.timestep_safety > 0.0 && self.timestep_safety <= 1.0) {
            return bad("dem.timestep_safety", "must be in (0, 1]".into());
        }
        if !(self.settle_gravity_scale > 0.0 && self.gravity_m_s2 >= 0.0) {
            return bad("dem.settle_gravity_scale", "must be > 0".into());
        }
        if !(self.skin_ratio > 0.0) {
            return bad("dem.skin_ratio", "must be > 0".into());
        }
        Ok(())
    }
}
