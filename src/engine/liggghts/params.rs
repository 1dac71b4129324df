//! [`LiggghtsParams`]: every value the LIGGGHTS decks need, in SI units.
//!
//! Built from a case with [`LiggghtsParams::from_case`], or by hand (tests,
//! scripts). The LIGGGHTS-specific numerics that the case schema does not
//! carry (settling gravity, insertion speed, the x/y offset that works around
//! LIGGGHTS' mesh-span check, the contact-model switches) have documented
//! defaults here; each one that departs from the seed is listed in
//! [`LiggghtsParams::notes`] and ends up in `dem.json`.

use crate::case::{Case, DiameterSpec, Shape};
use crate::model::ClumpLayout;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// One material's elastic and frictional data (seed Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialProps {
    pub density_kg_m3: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    /// Restitution coefficient e of eq. 5 (contact with a particle).
    pub restitution: f64,
    /// Sliding friction μ of eq. 10.
    pub friction: f64,
    /// Rolling friction μr (the cap μr |F_n| R* of the `epsd2` rolling spring; seed, after eq. 10).
    pub rolling_friction: f64,
}

/// How the adhesive stiffness k_adh of eq. 4 is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum AdhesionModel {
    /// LIGGGHTS' default `edinburgh` branch (`fixKc off`, Morrissey 2013):
    /// on unloading, k_adh = f_min / δ_min^x with f_min = 1.5 π Δγ a (a = the
    /// contact radius at the plastic overlap), capped at half the unloading
    /// force k2 δp^n. Δγ = [`EepaParams::surface_energy_j_m2`]; Δγ = 0 gives
    /// k_adh = 0 (no adhesive branch).
    SurfaceEnergy,
    /// `fixKc on`: constant k_adh = ratio · k1 (Thakur et al. 2014's form of
    /// eq. 4). LIGGGHTS 3.8 resets the history on the adhesive branch with
    /// δmax = ((k2+k_adh)/(k2−k1))·δ instead of its n-th root, so for n ≠ 1 a
    /// contact that reloads after reaching the adhesive branch stays attractive
    /// while it is pressed in (we measured particles falling through each other
    /// and beds exploding). Use only for monotonic unloading tests.
    ConstantStiffness { ratio: f64 },
}

/// EEPA contact parameters (seed eq. 3–10) beyond Table 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EepaParams {
    /// λp = 1 − k1/k2; LIGGGHTS' `UnloadingStiffness` is k2/k1 = 1/(1 − λp).
    /// Default 0.4 (case schema default: mid-range of the EEPA calibrations of
    /// Thakur et al., Powder Technol. 2014, for compressible cohesive powders).
    pub plasticity_ratio: f64,
    /// n of eq. 4 (LIGGGHTS `overlapExponent`). Seed: 1.5.
    pub overlap_exponent: f64,
    /// x of the adhesive branch k_adh δ^x (`adhesionExponent`). Default 1.5 (Thakur et al. 2014).
    pub adhesion_exponent: f64,
    /// f0 of eq. 4 in N, ≤ 0 is attractive (`pullOffForce`). Default 0.
    pub pull_off_force_n: f64,
    /// Δγ in J/m² (`surfaceEnergy`), used by [`AdhesionModel::SurfaceEnergy`]. Default 0.
    pub surface_energy_j_m2: f64,
    pub adhesion: AdhesionModel,
}

/// Particle shape as the decks need it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ParticleShape {
    Sphere,
    /// 9-sphere clump of [`ClumpLayout::ellipsoid`] (seed section 2.4).
    Ellipsoid {
        aspect_ratio: f64,
        spheres_per_particle: usize,
    },
}

/// One size class: diameter (sphere diameter or ellipsoid short axis) and how many.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeClass {
    pub diameter_m: f64,
    pub count: usize,
}

/// Everything the LIGGGHTS decks need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiggghtsParams {
    pub name: String,
    /// Random seed (LIGGGHTS wants primes > 10000; calsim derives them from this).
    pub seed: u64,
    pub shape: ParticleShape,
    /// Size classes with exact counts (from `Particles::sample_diameters`, so the
    /// native engine inserts the same list).
    pub sizes: Vec<SizeClass>,
    /// Side of the periodic square cross-section, m.
    pub box_side_m: f64,
    /// Domain height, m (0 = automatic: insertion room at 20 % solid fraction).
    pub domain_height_m: f64,
    /// Snapshot degrees (% of settled bed height), ascending, starting at 0.
    pub degrees_pct: Vec<f64>,
    /// Simulated top-plate speed, m/s (case speed × `dem.speed_scale`).
    pub plate_speed_m_s: f64,
    pub particle: MaterialProps,
    /// Steel top plate (LIGGGHTS atom type 3).
    pub top_plate: MaterialProps,
    /// Aluminium bottom plate (atom type 2).
    pub bottom_plate: MaterialProps,
    pub eepa: EepaParams,
    /// Time step, s. Measured stable limits with the `edinburgh` damping:
    /// 1e-10 s at 10 µm, 5e-11 s at 6 µm (scales as d^1.25, see [`auto_timestep`]);
    /// clumps use half of that for their smallest sub-sphere ([`clump_timestep`]).
    pub timestep_s: f64,
    /// Gravity during calendering, m/s² (case `dem.gravity_m_s2`).
    pub gravity_m_s2: f64,
    /// Gravity during settling, m/s². Default 1e5: at 9.81 m/s² a 50 µm fall
    /// takes ~3 ms = 3e7 steps; the accelerated fall changes only how fast the
    /// bed forms (the loose bed is then relaxed until its kinetic energy is small).
    pub settle_gravity_m_s2: f64,
    /// Solid fraction of the particles' bounding spheres in the insertion region
    /// (random sequential insertion with overlap check). Default 0.15: 0.25
    /// left 4 of 30 10 µm spheres uninserted in a 25 µm box.
    pub insertion_solid_fraction: f64,
    /// Downward speed given to inserted particles, m/s. Default 0.5.
    pub insertion_speed_m_s: f64,
    /// Settling ends when the kinetic energy of all particles is below
    /// this × N · m̄ · g_settle · d̄ (checked every `settle_check_every` steps). Default 1e-4.
    pub settle_energy_ratio: f64,
    pub settle_check_every: u64,
    /// Upper bound on settling steps; the run goes on (with a note) when reached.
    pub max_settle_steps: u64,
    /// Thermo (progress) output interval, steps.
    pub output_every: u64,
    /// Top-plate history (pressure.csv) interval, steps.
    pub history_every: u64,
    /// LIGGGHTS refuses meshes whose node coordinates (x, y and z mixed) span
    /// less than 1e-4 m (`multi_node_mesh_parallel_I.h`: "dimensions too
    /// small"); a 50 µm plate does. The decks therefore place the box at
    /// x, y ∈ [−offset − L, −offset], so a plate at any z ≥ 0 spans more than
    /// `offset`; calsim shifts positions back when reading dumps. Default 1e-4 m.
    pub xy_offset_m: f64,
    /// LIGGGHTS' tangential damping uses the normal k1 (not eq. 9's k_t) and made
    /// beds explode at dt = 1e-10 s (measured); off by default (a documented departure).
    pub tangential_damping: bool,
    /// Re-issue `pair_style` before calendering, which drops the particle–particle
    /// contact histories (tangential springs, EEPA plastic overlaps) built while
    /// settling. The native engine's `calender_from` starts a handed-over bed with
    /// fresh contacts, so parity studies set this to compare like with like
    /// (`tests/dem_parity_studies.rs::multisphere_ensemble`). Off by default: a LIGGGHTS run
    /// keeps its own history (and parameters written before this field read as off).
    #[serde(default)]
    pub drop_settling_contact_history: bool,
    /// Kill LIGGGHTS after this long (None: no limit).
    pub timeout_s: Option<f64>,
}

/// Stable time step for the smallest sphere diameter `d_min` (m): 1e-10 s ·
/// (d_min / 10 µm)^1.25 · 0.9, at most 1e-10 s. The `edinburgh` damping time m*/γn scales as
/// sqrt(m/k1) ∝ d^1.25; 1e-10 s at 10 µm and 5e-11 s at 6 µm were measured stable.
/// Capped at the seed's 1e-10 s (larger steps were not measured).
pub fn auto_timestep(d_min_m: f64) -> f64 {
    (0.9 * 1e-10 * (d_min_m / 10e-6).powf(1.25)).min(1e-10)
}

/// Time step for multi-sphere bodies whose smallest sub-sphere has diameter
/// `d_min_sub_m` (m): half of [`auto_timestep`] of that sub-sphere.
///
/// Why half: [`auto_timestep`] was measured on spheres; a clump's body collects
/// the contacts of all nine sub-spheres (plates and neighbours at once in a bed
/// 2–3 clumps thick), so near 30 % its summed contact stiffness per unit body
/// mass exceeds a lone sphere's and the step stability limit √(m/Σk) shrinks.
/// Measured (docs/liggghts.md, "Clumps in very thin beds"): a bed of 8 clumps
/// of 8 µm lost atoms near 25 % at `auto_timestep` (4.1e-11 s); at half of it
/// (2.1e-11 s) that bed and two others (other seeds) reached 30 % without loss.
/// An empirical margin, not a derived bound.
pub fn clump_timestep(d_min_sub_m: f64) -> f64 {
    0.5 * auto_timestep(d_min_sub_m)
}

impl LiggghtsParams {
    /// The engine's automatic time step: [`auto_timestep`] of the smallest
    /// sphere for spheres, [`clump_timestep`] of the smallest sub-sphere for clumps.
    pub fn auto_timestep_s(&self) -> Result<f64> {
        let d = 2.0 * self.min_sphere_radius_m()?;
        Ok(match self.shape {
            ParticleShape::Sphere => auto_timestep(d),
            ParticleShape::Ellipsoid { .. } => clump_timestep(d),
        })
    }

    /// Lower x and y bound of the LIGGGHTS box (see [`LiggghtsParams::xy_offset_m`]).
    pub fn origin_xy_m(&self) -> f64 {
        -(self.xy_offset_m + self.box_side_m)
    }

    /// Total number of particles (clumps count once).
    pub fn count(&self) -> usize {
        self.sizes.iter().map(|s| s.count).sum()
    }

    /// The clump layout for the ellipsoid of short axis `d` (None for spheres).
    pub fn clump(&self, d: f64) -> Result<Option<ClumpLayout>> {
        match &self.shape {
            ParticleShape::Sphere => Ok(None),
            ParticleShape::Ellipsoid {
                aspect_ratio,
                spheres_per_particle,
            } => ClumpLayout::ellipsoid(d, *aspect_ratio, *spheres_per_particle)
                .map(Some)
                .map_err(|e| Error::Usage(format!("ellipsoid clump for d = {d} m: {e}"))),
        }
    }

    /// Volume of one particle of short diameter `d` (the clump's volume for ellipsoids).
    pub fn particle_volume_m3(&self, d: f64) -> Result<f64> {
        Ok(match self.clump(d)? {
            Some(c) => c.clump_volume_m3,
            None => std::f64::consts::PI / 6.0 * d * d * d,
        })
    }

    /// Radius of the sphere bounding one particle of short diameter `d`.
    pub fn bounding_radius_m(&self, d: f64) -> Result<f64> {
        Ok(match self.clump(d)? {
            Some(c) => c.bounding_radius_m(),
            None => 0.5 * d,
        })
    }

    /// Smallest sphere radius in the simulation (sub-spheres for clumps).
    pub fn min_sphere_radius_m(&self) -> Result<f64> {
        let mut r = f64::INFINITY;
        for s in &self.sizes {
            r = r.min(match self.clump(s.diameter_m)? {
                Some(c) => c.min_radius_m(),
                None => 0.5 * s.diameter_m,
            });
        }
        Ok(r)
    }

    /// Check values LIGGGHTS would reject or that make the decks meaningless.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str| Err(Error::Usage(format!("LIGGGHTS parameters: {what}")));
        if self.sizes.is_empty() || self.count() == 0 {
            return bad("no particles");
        }
        if self
            .sizes
            .iter()
            .any(|s| s.diameter_m.is_nan() || s.diameter_m <= 0.0)
        {
            return bad("particle diameters must be positive");
        }
        if self.box_side_m.is_nan() || self.box_side_m <= 0.0 {
            return bad("box side must be positive");
        }
        let dmax = self.sizes.iter().map(|s| s.diameter_m).fold(0.0, f64::max);
        if self.box_side_m < 2.0 * dmax {
            return bad("box side must be at least two particle diameters (periodic images)");
        }
        if self.degrees_pct.is_empty()
            || self.degrees_pct.windows(2).any(|w| w[1] <= w[0])
            || self.degrees_pct[0] < 0.0
            || *self.degrees_pct.last().unwrap_or(&0.0) >= 100.0
        {
            return bad("degrees_pct must be ascending values in [0, 100)");
        }
        if !self.plate_speed_m_s.is_finite()
            || self.plate_speed_m_s <= 0.0
            || !self.timestep_s.is_finite()
            || self.timestep_s <= 0.0
        {
            return bad("plate speed and time step must be positive");
        }
        let lp = self.eepa.plasticity_ratio;
        if !(0.0..1.0).contains(&lp) {
            return bad("plasticity ratio must be in [0, 1)");
        }
        if !(self.particle.restitution > 0.05 && self.particle.restitution <= 1.0) {
            return bad("LIGGGHTS requires 0.05 < restitution <= 1");
        }
        if !(self.insertion_solid_fraction > 0.0 && self.insertion_solid_fraction < 0.5) {
            return bad("insertion solid fraction must be in (0, 0.5)");
        }
        if self.output_every == 0 || self.history_every == 0 || self.settle_check_every == 0 {
            return bad("output intervals must be positive");
        }
        Ok(())
    }

    /// Whether the contacts have any adhesion: a surface energy (`fixKc off`), a constant
    /// adhesive stiffness (`fixKc on`) or a pull-off force. With the defaults, none.
    pub fn cohesive(&self) -> bool {
        let adhesive_branch = match self.eepa.adhesion {
            AdhesionModel::SurfaceEnergy => self.eepa.surface_energy_j_m2 > 0.0,
            AdhesionModel::ConstantStiffness { ratio } => ratio > 0.0,
        };
        adhesive_branch || self.eepa.pull_off_force_n != 0.0
    }

    /// Ways this engine's model departs from the seed's, with numbers, for `dem.json`
    /// (the manifest and `summary.md` carry them) and `calsim status`.
    pub fn notes(&self) -> Vec<String> {
        let n = self.eepa.overlap_exponent;
        // LIGGGHTS' γ_n uses k1 where eq. 5 with the tangent stiffness uses n k1 δ^(n−1):
        // the ratio of the coefficients is (n δ^(n−1))^(−1/2).
        let over = |delta: f64| (n * delta.powf(n - 1.0)).powf(-0.5);
        let mut notes = vec![
            "no binder bonds: LIGGGHTS-PUBLIC 3.8 has no granular bond model, so the seed's eq. 11-16 are not run (the native engine's default bed is bonded)".to_string(),
            if self.cohesive() {
                format!(
                    "cohesion on, by EEPA adhesion (not the seed's binder): {} (surface energy {} J/m^2, pull-off force {} N)",
                    match self.eepa.adhesion {
                        AdhesionModel::SurfaceEnergy => "edinburgh fixKc off, k_adh from the surface energy (Morrissey 2013)".to_string(),
                        AdhesionModel::ConstantStiffness { ratio } => format!("edinburgh fixKc on, k_adh = {ratio} k1"),
                    },
                    self.eepa.surface_energy_j_m2,
                    self.eepa.pull_off_force_n
                )
            } else {
                "cohesion off: surface energy 0 J/m^2 and pull-off force 0 N, so the contacts have no adhesion at all and the bed has no cohesion (set contact.surface_energy_j_m2 or contact.pull_off_force_n for EEPA adhesion)".to_string()
            },
            "tangential stiffness 8 G* sqrt(R* delta), i.e. xi = 1 (the seed's xi = 0.4): LIGGGHTS 3.8's tangential history model has no multiplier".to_string(),
            format!(
                "normal damping {:.0}x the seed's eq. 5 at delta = 10 nm ({:.0}x at 100 nm): LIGGGHTS evaluates eq. 5 with k1 (N/m^1.5) as a linear stiffness instead of the tangent stiffness n*k1*delta^(n-1)",
                over(1e-8),
                over(1e-7)
            ),
            "rolling resistance: epsd2 rolling spring capped at mu_r |F_n| R* (the seed's torque for a plate contact; for a particle pair R* is half the seed's lever for equal spheres); torsion not resisted".to_string(),
            format!(
                "settling under accelerated gravity {} m/s^2 with insertion speed {} m/s, calendering under {} m/s^2",
                self.settle_gravity_m_s2, self.insertion_speed_m_s, self.gravity_m_s2
            ),
        ];
        if !self.tangential_damping {
            notes.push("tangential damping (eq. 9) off: LIGGGHTS computes it from k1 and it is unstable at the seed's time step".to_string());
        }
        notes
    }

    /// Build the parameters from a validated case.
    pub fn from_case(case: &Case) -> Result<LiggghtsParams> {
        let p = &case.particles;
        let shape = match p.shape {
            Shape::Sphere => ParticleShape::Sphere,
            Shape::Ellipsoid => ParticleShape::Ellipsoid {
                aspect_ratio: p.aspect_ratio,
                spheres_per_particle: p.spheres_per_particle,
            },
        };
        let sizes = match &p.diameter_um {
            DiameterSpec::Mono(d) => vec![SizeClass {
                diameter_m: d * 1e-6,
                count: p.count,
            }],
            _ => size_classes(&p.sample_diameters(case.seed)),
        };
        let mut params = LiggghtsParams {
            name: case.name.clone(),
            seed: case.seed,
            shape,
            sizes,
            box_side_m: case.domain.side_um * 1e-6,
            domain_height_m: case.domain.height_um * 1e-6,
            degrees_pct: case.calendering.degrees_pct.clone(),
            plate_speed_m_s: case.calendering.plate_speed_m_s * case.dem.speed_scale,
            particle: material(&case.materials.particle, case.dem.density_scale),
            top_plate: material(&case.materials.top_plate, 1.0),
            bottom_plate: material(&case.materials.bottom_plate, 1.0),
            eepa: EepaParams {
                plasticity_ratio: case.contact.plasticity_ratio,
                overlap_exponent: case.contact.overlap_exponent,
                adhesion_exponent: case.contact.adhesion_exponent,
                pull_off_force_n: case.contact.pull_off_force_n,
                surface_energy_j_m2: case.contact.surface_energy_j_m2,
                adhesion: AdhesionModel::SurfaceEnergy,
            },
            timestep_s: if case.dem.timestep_s > 0.0 {
                case.dem.timestep_s
            } else {
                auto_timestep(p.min_diameter_m())
            },
            gravity_m_s2: case.dem.gravity_m_s2,
            ..LiggghtsParams::defaults()
        };
        if case.dem.timestep_s <= 0.0 {
            // Clumps: the smallest sub-sphere sets the limit, halved (see
            // `clump_timestep`: measured unstable at 30 % otherwise).
            params.timestep_s = params.auto_timestep_s()?;
        }
        params.output_every = case.dem.output_every.max(1);
        params.history_every = case.dem.output_every.max(1);
        let max_steps = (case.dem.max_settle_time_s / params.timestep_s).ceil();
        if max_steps.is_finite() && max_steps > 0.0 {
            params.max_settle_steps = max_steps as u64;
        }
        if !params.degrees_pct.contains(&0.0) {
            params.degrees_pct.insert(0, 0.0);
        }
        params.validate()?;
        Ok(params)
    }

    /// Defaults for everything a case does not set (a 30-sphere, 10 µm bed in a 25 µm box).
    pub fn defaults() -> LiggghtsParams {
        let particle = MaterialProps {
            density_kg_m3: 4740.0,
            youngs_modulus_pa: 75e9,
            poisson_ratio: 0.25,
            restitution: 0.25,
            friction: 0.12,
            rolling_friction: 0.01,
        };
        LiggghtsParams {
            name: "liggghts".into(),
            seed: 1,
            shape: ParticleShape::Sphere,
            sizes: vec![SizeClass {
                diameter_m: 10e-6,
                count: 30,
            }],
            box_side_m: 25e-6,
            domain_height_m: 0.0,
            degrees_pct: vec![0.0, 10.0, 20.0, 30.0],
            plate_speed_m_s: 1.0,
            top_plate: MaterialProps {
                density_kg_m3: 7900.0,
                youngs_modulus_pa: 208e9,
                poisson_ratio: 0.3,
                ..particle.clone()
            },
            bottom_plate: MaterialProps {
                density_kg_m3: 2700.0,
                youngs_modulus_pa: 69e9,
                poisson_ratio: 0.3,
                ..particle.clone()
            },
            particle,
            eepa: EepaParams {
                plasticity_ratio: 0.4,
                overlap_exponent: 1.5,
                adhesion_exponent: 1.5,
                pull_off_force_n: 0.0,
                surface_energy_j_m2: 0.0,
                adhesion: AdhesionModel::SurfaceEnergy,
            },
            timestep_s: 1e-10,
            gravity_m_s2: 9.81,
            settle_gravity_m_s2: 1e5,
            insertion_solid_fraction: 0.15,
            insertion_speed_m_s: 0.5,
            settle_energy_ratio: 1e-4,
            settle_check_every: 10_000,
            max_settle_steps: 3_000_000,
            output_every: 2000,
            history_every: 2000,
            xy_offset_m: 1e-4,
            tangential_damping: false,
            drop_settling_contact_history: false,
            timeout_s: None,
        }
    }
}

fn material(m: &crate::case::Material, density_scale: f64) -> MaterialProps {
    MaterialProps {
        density_kg_m3: m.density_kg_m3 * density_scale,
        youngs_modulus_pa: m.youngs_modulus_pa,
        poisson_ratio: m.poisson_ratio,
        restitution: m.restitution,
        friction: m.friction,
        rolling_friction: m.rolling_friction,
    }
}

/// Group a list of diameters into classes (diameters equal to 1 nm count as one).
pub fn size_classes(diameters_m: &[f64]) -> Vec<SizeClass> {
    let mut classes: Vec<SizeClass> = Vec::new();
    for &d in diameters_m {
        let key = (d * 1e9).round();
        match classes
            .iter_mut()
            .find(|c| (c.diameter_m * 1e9).round() == key)
        {
            Some(c) => c.count += 1,
            None => classes.push(SizeClass {
                diameter_m: key * 1e-9,
                count: 1,
            }),
        }
    }
    classes.sort_by(|a, b| a.diameter_m.total_cmp(&b.diameter_m));
    classes
}

#[cfg(test)]
mod tests {

    #[test]
    fn notes_name_the_missing_bonds_and_the_cohesion_state() {
        let mut p = LiggghtsParams::defaults();
        assert!(!p.cohesive());
        let notes = p.notes().join("\n");
        assert!(notes.contains("no binder bonds"), "{notes}");
        assert!(notes.contains("cohesion off"), "{notes}");
        assert!(notes.contains("xi = 1"), "{notes}");
        // (1.5 * sqrt(1e-8))^(-1/2) = 81.6: the damping ratio printed with its number.
        assert!(notes.contains("normal damping 82x"), "{notes}");
        p.eepa.surface_energy_j_m2 = 0.1;
        assert!(p.cohesive());
        let notes = p.notes().join("\n");
        assert!(
            notes.contains("no binder bonds") && notes.contains("cohesion on"),
            "{notes}"
        );
        assert!(!notes.contains("cohesion off"), "{notes}");
    }
    use super::*;

    #[test]
    fn timestep_matches_measured_limits() {
        assert!(auto_timestep(10e-6) <= 1e-10);
        assert!(auto_timestep(6e-6) <= 5e-11);
        assert!(auto_timestep(6e-6) > 4e-11);
    }

    #[test]
    fn classes_group_equal_diameters() {
        let c = size_classes(&[6e-6, 8e-6, 6e-6, 8.0000000001e-6]);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].count, 2);
        assert_eq!(c[1].count, 2);
    }

    #[test]
    fn defaults_validate() {
        LiggghtsParams::defaults().validate().unwrap();
        let mut p = LiggghtsParams::defaults();
        p.degrees_pct = vec![0.0, 20.0, 10.0];
        assert!(p.validate().is_err());
    }
}

#[cfg(test)]
mod from_case_tests {
    use super::*;
    use crate::case::presets::{preset_case, PRESETS};

    #[test]
    fn every_preset_maps_to_valid_parameters() {
        for preset in PRESETS.iter() {
            let case = preset_case(preset.name).unwrap();
            let p = LiggghtsParams::from_case(&case).unwrap();
            assert_eq!(p.count(), case.particles.count, "{}", preset.name);
            assert_eq!(p.degrees_pct[0], 0.0);
            assert!(p.timestep_s <= 1e-10, "{}: {}", preset.name, p.timestep_s);
            assert_eq!(
                p.plate_speed_m_s,
                case.calendering.plate_speed_m_s * case.dem.speed_scale
            );
        }
    }

    #[test]
    fn ellipsoid_step_follows_the_smallest_sub_sphere() {
        let case = preset_case("ellipsoid-10um").unwrap();
        let p = LiggghtsParams::from_case(&case).unwrap();
        let r = p.min_sphere_radius_m().unwrap();
        assert!(r < 5e-6);
        assert_eq!(p.timestep_s, clump_timestep(2.0 * r));
        assert_eq!(p.timestep_s, 0.5 * auto_timestep(2.0 * r));
    }

    #[test]
    fn sphere_step_is_the_smallest_sphere_auto_step() {
        let case = preset_case("sphere-10um").unwrap();
        let p = LiggghtsParams::from_case(&case).unwrap();
        assert_eq!(
            p.timestep_s,
            auto_timestep(2.0 * p.min_sphere_radius_m().unwrap())
        );
    }
}
