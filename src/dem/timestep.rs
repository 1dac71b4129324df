//! The time-step rule.
//!
//! `Δt = safety × Δt_R × √(1 − λ_p)`, with the Rayleigh time step of the smallest
//! sphere `Δt_R = π R √(ρ/G) / (0.1631 ν + 0.8766)` (ρ after density scaling) and
//! `√(1 − λ_p) = √(k1/k2)` because the EEPA unloading branch is k2/k1 times stiffer
//! than the Hertzian loading branch the Rayleigh estimate stands for. Bonds add
//! `Δt ≤ safety × 2 / ω_b` with `ω_b = √(k_n,b A_b / m*)` for the lightest bonded pair.
//! In `liggghts_compat` mode the normal dashpot uses k1 as a linear stiffness and is
//! strongly over-damped, so the explicit dashpot limit `Δt ≤ safety × 2 m*/γ_n`
//! (γ_n = √(4 m* k1 / (1 + (π/ln e)²)), R* = R_min/2, m* = m_min/2) is applied too —
//! about 1e-10 s for 10 µm spheres, LIGGGHTS' own step. Default safety 0.2. Multi-sphere
//! clumps take [`CLUMP_STEP_FACTOR`] of that step (measured, see there). A fixed
//! `timestep_s` in the case overrides the rule.

use super::params::DemParams;

/// The fraction of the sphere rule's step that beds of multi-sphere clumps get.
///
/// Why: the Rayleigh step of the smallest sub-sphere stands for one sphere's contact, but a
/// clump's body collects the contacts of all its sub-spheres (a clump lying on the plate or
/// on a neighbour touches with several at once). The other suspect, the lever of a tip
/// contact making the body act lighter than a sphere, is ruled out: the lightest contact on
/// the seed's ellipsoid sees 2.4 end-sphere masses ([`clump_min_effective_mass_ratio`]), so a
/// single contact allows a larger step than the rule, not a smaller one. Measured with
/// `calsim run --stop-after dem` (seed contacts, bonds on, default speed;
/// scripts/dem-presets.sh, docs/dem.md): at the sphere rule `ellipsoid-12um` (8.47e-10 s)
/// and `ellipsoid-10um` (7.06e-10 s) never reached the settling criterion and blew up after
/// 3.0e-4 and 3.3e-4 s of settling — a slow heating, not the immediate divergence of a
/// single over-stiff contact; `ellipsoid-12um` at 0.75 of the rule also blew up (2.9e-4 s),
/// at 0.5 it settled in 1.3e-4 s and reached 30 % with every body. 0.4 keeps a margin below
/// the stable 0.5. An empirical margin, like LIGGGHTS'
/// (`engine::liggghts::params::clump_timestep`), not a derived bound.
pub const CLUMP_STEP_FACTOR: f64 = 0.4;

/// Rayleigh critical time step of a sphere of radius `r`.
pub fn rayleigh(r: f64, density: f64, shear_modulus: f64, poisson: f64) -> f64 {
    std::f64::consts::PI * r * (density / shear_modulus).sqrt() / (0.1631 * poisson + 0.8766)
}

/// The time step for `params` whose smallest sphere has radius `r_min` and lightest
/// body mass `m_min`; `clumps` when any body is a multi-sphere clump.
pub fn choose(params: &DemParams, r_min: f64, m_min: f64, clumps: bool) -> f64 {
    if let Some(dt) = params.timestep_s {
        return dt;
    }
    let p = &params.particle;
    let t_r = rayleigh(
        r_min,
        params.effective_density_kg_m3(),
        p.shear_modulus_pa(),
        p.poisson_ratio,
    );
    let mut dt = params.timestep_safety * t_r * (1.0 - params.contact.plasticity_ratio).sqrt();
    if params.liggghts_compat {
        let c = &params.contact;
        let inv_e = 2.0 * (1.0 - p.poisson_ratio * p.poisson_ratio) / p.youngs_modulus_pa;
        let k1 = 4.0 / 3.0 * (0.5 * r_min).sqrt() / inv_e;
        let m_eff = 0.5 * m_min;
        let le = c.restitution.ln();
        if le != 0.0 {
            let r = std::f64::consts::PI / le;
            let gamma = (4.0 * m_eff * k1 / (1.0 + r * r)).sqrt();
            dt = dt.min(params.timestep_safety * 2.0 * m_eff / gamma);
        }
    }
    if params.bonds.enabled {
        let rb = params.bonds.radius_ratio * r_min;
        let k = params.bonds.normal_stiffness_n_m3 * std::f64::consts::PI * rb * rb;
        let w = (k / (0.5 * m_min)).sqrt();
        dt = dt.min(params.timestep_safety * 2.0 / w);
    }
    if clumps {
        dt *= CLUMP_STEP_FACTOR;
    }
    dt
}

/// The smallest effective mass a contact on a rigid clump sees, over its sub-spheres and
/// every contact normal, divided by the mass of its smallest sub-sphere (the mass the
/// sphere rule's Rayleigh step stands for); `density` cancels and is not needed.
///
/// A normal force along n at the point p of the body (centre of mass at the origin)
/// accelerates that point along n as a mass m_eff with 1/m_eff = 1/M + (p×n)ᵀ I⁻¹ (p×n)
/// (rigid-body impulse response). For a sub-sphere at x_s on the long axis and a contact
/// point p = x_s e_x + r_s n, p×n = x_s (e_x×n) has no axial component, so with the
/// transverse moment I_t the lever term is x_s² (1 − n_x²) / I_t, largest for a normal
/// across the axis at the end sphere: m_eff,min = 1 / (1/M + x_max²/I_t).
pub fn clump_min_effective_mass_ratio(layout: &crate::model::ClumpLayout) -> f64 {
    let m_body = layout.clump_volume_m3;
    let i_t = layout.inertia_per_density_m5[1];
    let x_max = layout
        .spheres
        .iter()
        .map(|s| s.offset_m[0].abs())
        .fold(0.0, f64::max);
    let m_eff = 1.0 / (1.0 / m_body + x_max * x_max / i_t);
    let r = layout.min_radius_m();
    m_eff / (4.0 / 3.0 * std::f64::consts::PI * r * r * r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ClumpLayout;

    /// The lever of a tip contact does not make a clump lighter than the sphere rule
    /// assumes: for the seed's 9-sphere ellipsoids (aspect 1.5, any size: the ratio is
    /// scale-free) the lightest contact sees more than twice the end sphere's mass.
    #[test]
    fn a_tip_contact_sees_more_than_the_end_spheres_mass() {
        for d in [6e-6, 12e-6] {
            let l = ClumpLayout::ellipsoid(d, 1.5, 9).unwrap();
            let ratio = clump_min_effective_mass_ratio(&l);
            eprintln!("d {d}: m_eff,min / m_end = {ratio}");
            assert!(ratio > 2.0, "{ratio}");
        }
        // A one-sphere "clump" has no lever: m_eff = its mass.
        let s = ClumpLayout::ellipsoid(10e-6, 1.0, 1).unwrap();
        assert!((clump_min_effective_mass_ratio(&s) - 1.0).abs() < 1e-6);
    }
}
