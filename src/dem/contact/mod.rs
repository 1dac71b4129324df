//! Contact models: small units behind one trait, evaluated in a fixed order per contact.
//!
//! - [`normal_eepa`]: [`EepaNormal`], the EEPA normal force (seed eq. 3–6).
//! - [`tangential`]: [`TangentialSpring`], the tangential spring–dashpot with history (eq. 7–10).
//! - [`rolling`]: [`RollingSpring`], the rolling spring limited by the seed's constant
//!   directional torque (after eq. 10).
//! - [`bond`]: [`BinderBond`], the Potyondy–Cundall binder bond (eq. 11–16); it has its own
//!   state ([`BondState`]) because a bond is not a contact.
//! - [`PairMaterial`] (effective E*, G*, coefficients of a kind of contact),
//!   [`PairConstants`] (k1, R*, m*, the compat γ_n of one pair, computed once per
//!   neighbour-list build), [`evaluate`] / [`evaluate_with`] (the three units in order).
//!
//! Each unit has two flavours chosen by [`PairMaterial::compat`]: the seed's equations
//! (default), or LIGGGHTS 3.8's `model edinburgh fixKc on` / `tangential history` /
//! `rolling_friction epsd2`, reproduced expression by expression so that the two engines can
//! be compared like for like. The differences are listed in each unit's doc.
//!
//! Sign conventions: the normal `n` points from j to i (for a plate: from the plate
//! into the sphere); `v_rel` is the velocity of i's contact point relative to j's, so
//! `v_rel·n > 0` means the surfaces separate.

pub mod bond;
pub mod normal_eepa;
pub mod rolling;
pub mod tangential;

pub use bond::{BinderBond, BondGeometry, BondKinematics, BondState};
pub use normal_eepa::EepaNormal;
pub use rolling::RollingSpring;
pub use tangential::TangentialSpring;

use super::params::{ContactParams, Material};
use super::vec3::V3;

/// `x^n` with the exponents the EEPA units use in practice done without `powf`
/// (n = 1.5 → x·√x, 1 → x, 0.5 → √x): `powf` was ~45 % of a calendering step's time.
/// Equal to `powf` within one ulp.
#[inline]
pub fn pow_n(x: f64, n: f64) -> f64 {
    if n == 1.5 {
        x * x.sqrt()
    } else if n == 1.0 {
        x
    } else if n == 0.5 {
        x.sqrt()
    } else {
        x.powf(n)
    }
}

/// Effective properties of one kind of contact (particle–particle, particle–plate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairMaterial {
    /// E* with 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
    pub e_star: f64,
    /// G* with 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j (the LIGGGHTS/EDEM definition).
    pub g_star: f64,
    /// ln e (0 for e = 1: no damping).
    pub ln_e: f64,
    pub friction: f64,
    pub rolling_friction: f64,
    pub exponent: f64,
    pub adhesion_exponent: f64,
    /// k2 / k1 = 1 / (1 − λ_p).
    pub k2_over_k1: f64,
    pub f0_n: f64,
    /// k_adh / k1.
    pub kadh_over_k1: f64,
    /// ξ of eq. 8.
    pub tangential_multiplier: f64,
    /// LIGGGHTS 3.8 flavour instead of the seed's equations.
    pub compat: bool,
    /// λ = (1 − k1/k2)^(1/n) of the compat `fixKc off` branch (a constant of the pair).
    pub plastic_lambda: f64,
    /// [`PairMaterial::damping_factor`], computed once.
    pub damping: f64,
}

impl PairMaterial {
    /// The contact between materials `a` and `b` with the interaction coefficients `c`.
    pub fn new(a: &Material, b: &Material, c: &ContactParams, compat: bool) -> PairMaterial {
        let inv_e = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_pa
            + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_pa;
        let inv_g = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_pa
            + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_pa;
        PairMaterial {
            e_star: 1.0 / inv_e,
            g_star: 1.0 / inv_g,
            ln_e: c.restitution.ln(),
            friction: c.friction,
            rolling_friction: c.rolling_friction,
            exponent: c.exponent,
            adhesion_exponent: c.adhesion_exponent,
            k2_over_k1: 1.0 / (1.0 - c.plasticity_ratio),
            f0_n: c.f0_n,
            kadh_over_k1: c.adhesion_stiffness_ratio,
            tangential_multiplier: c.tangential_multiplier,
            compat,
            plastic_lambda: c.plasticity_ratio.powf(1.0 / c.exponent),
            damping: Self::damping_of(c.restitution.ln()),
        }
    }

    /// Loading stiffness k1 = 4/3·√R*·E* (after eq. 4).
    #[inline]
    pub fn k1(&self, r_eff: f64) -> f64 {
        4.0 / 3.0 * r_eff.sqrt() * self.e_star
    }

    /// The factor `sqrt(4 / (1 + (π/ln e)²))` of eq. 5 and 9, so that β = factor·√(m*·k).
    #[inline]
    pub fn damping_factor(&self) -> f64 {
        self.damping
    }

    fn damping_of(ln_e: f64) -> f64 {
        if ln_e == 0.0 {
            return 0.0;
        }
        let r = std::f64::consts::PI / ln_e;
        (4.0 / (1.0 + r * r)).sqrt()
    }
}

/// The geometry and relative motion of one contact at the current step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKinematics {
    /// Normal overlap δ > 0.
    pub overlap: f64,
    /// Unit normal from j to i.
    pub normal: V3,
    /// R* = R_i R_j / (R_i + R_j); for a plate R_i.
    pub r_eff: f64,
    /// m* of eq. 6 (body masses; for a plate the sphere's body mass).
    pub m_eff: f64,
    /// Distance from i's centre to the contact point.
    pub lever_i: f64,
    /// Distance from j's centre to the contact point (0 for a plate).
    pub lever_j: f64,
    /// Velocity of i's contact point relative to j's (includes rotation).
    pub v_rel: V3,
    /// ω_i − ω_j.
    pub omega_rel: V3,
    pub dt: f64,
}

/// Contact history carried from step to step (reset when the surfaces separate).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairHistory {
    /// Seed flavour: δ_pⁿ, the plastic overlap to the power n. LIGGGHTS flavour: its
    /// `history[0]` (deltaMax with `fixKc on`, the plastic overlap δ_p,max with `fixKc off`).
    pub plastic: f64,
    /// LIGGGHTS flavour, `fixKc off`: the previous step's overlap (`history[1]`).
    pub prev: f64,
    /// Seed flavour: the tangential spring force f_ts (eq. 7). LIGGGHTS flavour: the
    /// accumulated tangential displacement ("shear").
    pub shear: V3,
    /// The rolling spring's torque (on i in the seed flavour, LIGGGHTS' `r_torque_old`
    /// in the LIGGGHTS flavour).
    pub rolling: V3,
}

/// What the units produce for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairForces {
    /// Total normal force along `n` (positive pushes i away from j), eq. 3.
    pub normal_force: f64,
    /// The hysteretic spring part f_hys of eq. 4 (includes f0).
    pub f_hys: f64,
    /// Adhesive part k_adh·δˣ (for the Coulomb limit of eq. 10).
    pub f_adh: f64,
    /// LIGGGHTS' `kn` (4/3·Y*·√R*), kept for the LIGGGHTS-flavoured units.
    pub kn: f64,
    /// The normal damping coefficient β_n (LIGGGHTS `gamman`).
    pub gamma_n: f64,
    /// Total force on i (normal + tangential); the force on j is its negative.
    pub force_i: V3,
    /// Torque on i about i's centre.
    pub torque_i: V3,
    /// Torque on j about j's centre.
    pub torque_j: V3,
}

/// One contact model unit (the LIGGGHTS idea: a small named unit, found by its name).
pub trait ContactModel {
    /// Short name, as in LIGGGHTS' `pair_style granular model ...`.
    fn name(&self) -> &'static str;
    /// Add this unit's contribution to `out`, updating the history.
    fn apply(
        &self,
        m: &PairMaterial,
        k: &ContactKinematics,
        h: &mut PairHistory,
        out: &mut PairForces,
    );
}

/// The parts of a contact's coefficients that depend only on the two bodies (R*, m*),
/// not on the overlap: the loading stiffness k1 = 4/3·√R*·E* (after eq. 4) and the
/// LIGGGHTS-flavour damping coefficient γ_n = factor·√(m*·k1). The native engine
/// computes them once per neighbour-list build for every listed pair (saving two square
/// roots and two divisions per contact and step); the values are bit-identical to the
/// ones the units compute on the fly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairConstants {
    /// R* (as in [`ContactKinematics::r_eff`]).
    pub r_eff: f64,
    /// m* (as in [`ContactKinematics::m_eff`]).
    pub m_eff: f64,
    /// k1 = [`PairMaterial::k1`]`(r_eff)`.
    pub k1: f64,
    /// `liggghts_compat` only: γ_n = damping factor·√(m*·k1) (0 in the seed flavour,
    /// where β of eq. 5 depends on the overlap).
    pub gamma_k1: f64,
}

impl PairConstants {
    /// The constants of a contact of material `m` with R* = `r_eff`, m* = `m_eff`.
    #[inline]
    pub fn new(m: &PairMaterial, r_eff: f64, m_eff: f64) -> PairConstants {
        let k1 = m.k1(r_eff);
        PairConstants {
            r_eff,
            m_eff,
            k1,
            gamma_k1: if m.compat {
                m.damping_factor() * (m_eff * k1).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// Evaluate normal, tangential and rolling units on one touching contact, in that order.
#[inline]
pub fn evaluate(m: &PairMaterial, k: &ContactKinematics, h: &mut PairHistory) -> PairForces {
    evaluate_with(m, k, &PairConstants::new(m, k.r_eff, k.m_eff), h)
}

/// [`evaluate`] with the pair's constants computed beforehand (`c` must be
/// `PairConstants::new(m, k.r_eff, k.m_eff)`; the result is then bit-identical).
#[inline]
pub fn evaluate_with(
    m: &PairMaterial,
    k: &ContactKinematics,
    c: &PairConstants,
    h: &mut PairHistory,
) -> PairForces {
    let mut out = PairForces::default();
    EepaNormal::apply_with(m, k, c, h, &mut out);
    TangentialSpring.apply(m, k, h, &mut out);
    RollingSpring.apply(m, k, h, &mut out);
    out
}
