//! Rolling resistance: an elastic–plastic spring (EPSD type) whose limiting torque is the
//! seed's constant directional torque.
//!
//! The seed states, after eq. 10, a constant directional torque `η_i = −μ_r |f_hys| s_i ω̂`
//! (s_i the distance from i's centre to the contact point, ω̂ the unit relative angular
//! velocity). Applied literally it reverses with the sign of ω every step near rest: a
//! body at rest under load chatters at |Δω| = μ_r |f_hys| s Δt / I per step and never
//! comes to rest. Both flavours therefore use a rolling spring instead, whose torque is
//! limited to the seed's magnitude (Iwashita & Oda 1998; Ai, Chen, Rotter & Ooi,
//! *Powder Technol.* 206 (2011) 269, "model C"; LIGGGHTS' `epsd2`):
//!
//! ```text
//! M ← M + (−k_r ω_rel Δt)                    spring, k_r = k_t R*²
//! |M| ≤ M_max = μ_r |f_hys| s_i              the seed's torque as the plastic limit
//! η_i = M − C_r ω_rel   while |M| < M_max     dashpot only in the elastic regime
//! η_i = M               at the limit          (the seed's constant torque, rolling)
//! η_j = −η_i s_j / s_i                        (the seed gives j its own lever s_j)
//! ```
//!
//! Seed flavour (default): k_t = 8 ξ G* √(R* δ) of the tangential unit (eq. 8), R* the
//! pair's (a plate's: R_i), the full relative angular velocity as in the seed's ω̂ (no
//! torsion removed), and a dashpot `C_r = √(4 I_r k_r / (1 + (π/ln e)²))` of the same
//! form and restitution as eq. 5 and 9, with the rolling inertia of Ai et al.,
//! `I_r = 1.4 m* s_i s_j` (a plate: `1.4 m s_i²`; exact for equal spheres). The stored
//! torque is not rotated with the contact normal (as in LIGGGHTS).
//!
//! LIGGGHTS flavour (`rolling_model_epsd2.h`, what the LIGGGHTS decks run): the torsional
//! part of ω_rel removed, `k_r = k_t R*²` with LIGGGHTS' `kt` = 8 G* √(R* δ) (no ξ),
//! limit `μ_r |F_n| R*` with the full (damped, clipped) normal force and R* = R_i for a
//! plate, no dashpot, equal and opposite torques on i and j.
//!
//! (LIGGGHTS' `cdt`, which the decks used before, limits the torque to `μ_r k_n δ R*`
//! with k_n = 4/3 E* √R* of `edinburgh` in N/m^1.5: μ_r |F_n| R* / √δ, 10⁴ × the seed's
//! at δ = 10 nm. See docs/liggghts.md.)

use super::{ContactKinematics, ContactModel, PairForces, PairHistory, PairMaterial};
use crate::dem::vec3::{axpy, dot, norm, scale};

/// The rolling-resistance unit.
#[derive(Debug, Clone, Copy, Default)]
pub struct RollingSpring;

/// The rolling inertia factor 1.4 = 2/5 + 1 of a sphere rolling about its contact point
/// (Ai et al. 2011).
const ROLLING_INERTIA_FACTOR: f64 = 1.4;

impl ContactModel for RollingSpring {
    fn name(&self) -> &'static str {
        "epsd2"
    }

    #[inline]
    fn apply(
        &self,
        m: &PairMaterial,
        k: &ContactKinematics,
        h: &mut PairHistory,
        out: &mut PairForces,
    ) {
        if m.rolling_friction == 0.0 {
            return;
        }
        let sqrt_rd = (k.r_eff * k.overlap).sqrt();
        if !m.compat {
            let w = k.omega_rel;
            let kt = 8.0 * m.tangential_multiplier * m.g_star * sqrt_rd;
            let kr = kt * k.r_eff * k.r_eff;
            let mut torque = axpy(h.rolling, -kr * k.dt, w);
            let limit = m.rolling_friction * out.f_hys.abs() * k.lever_i;
            let mag = norm(torque);
            if mag > limit {
                torque = if mag > 0.0 {
                    scale(torque, limit / mag)
                } else {
                    torque
                };
                h.rolling = torque;
            } else {
                h.rolling = torque;
                let arm2 = if k.lever_j > 0.0 {
                    k.lever_i * k.lever_j
                } else {
                    k.lever_i * k.lever_i
                };
                let inertia = ROLLING_INERTIA_FACTOR * k.m_eff * arm2;
                let c_r = m.damping_factor() * (inertia * kr).sqrt();
                torque = axpy(torque, -c_r, w);
            }
            out.torque_i = axpy(out.torque_i, 1.0, torque);
            out.torque_j = axpy(out.torque_j, -k.lever_j / k.lever_i, torque);
        } else {
            let w = k.omega_rel;
            let wt = axpy(w, -dot(w, k.normal), k.normal);
            let kr = 8.0 * m.g_star * sqrt_rd * k.r_eff * k.r_eff;
            let mut r = axpy(h.rolling, k.dt * kr, wt);
            let limit = out.normal_force.abs() * k.r_eff * m.rolling_friction;
            let mag = norm(r);
            if mag > limit {
                r = scale(r, limit / mag);
            }
            h.rolling = r;
            out.torque_i = axpy(out.torque_i, -1.0, r);
            out.torque_j = axpy(out.torque_j, 1.0, r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::contact::EepaNormal;
    use crate::dem::params::{ContactParams, Material};

    fn kin(omega_y: f64) -> ContactKinematics {
        ContactKinematics {
            overlap: 20e-9,
            normal: [0.0, 0.0, 1.0],
            r_eff: 2.5e-6,
            m_eff: 1.2e-12,
            lever_i: 4.99e-6,
            lever_j: 4.99e-6,
            v_rel: [0.0; 3],
            omega_rel: [0.0, omega_y, 0.0],
            dt: 1e-9,
        }
    }

    /// Spinning at constant ω: the spring torque grows by k_r ω Δt per step, then holds at
    /// the seed's μ_r |f_hys| s_i (seed) or μ_r |F_n| R* (LIGGGHTS), opposing ω.
    #[test]
    fn spring_grows_then_holds_at_the_seed_torque() {
        let c = ContactParams::default();
        for compat in [false, true] {
            let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, compat);
            let k = kin(300.0);
            let mut h = PairHistory::default();
            let xi = if compat { 1.0 } else { 0.4 };
            let kr = 8.0 * xi * m.g_star * (k.r_eff * k.overlap).sqrt() * k.r_eff * k.r_eff;
            let mut saturated_at = None;
            for step in 1..=5_000u32 {
                let mut out = PairForces::default();
                EepaNormal.apply(&m, &k, &mut h, &mut out);
                RollingSpring.apply(&m, &k, &mut h, &mut out);
                let limit = if compat {
                    0.01 * out.normal_force * k.r_eff
                } else {
                    0.01 * out.f_hys * k.lever_i
                };
                let spring = norm(h.rolling);
                if spring < limit * (1.0 - 1e-12) {
                    let expect = kr * 300.0 * 1e-9 * step as f64;
                    assert!((spring / expect - 1.0).abs() < 1e-9, "step {step}");
                    assert!(saturated_at.is_none());
                } else {
                    saturated_at.get_or_insert(step);
                    assert!((spring / limit - 1.0).abs() < 1e-12);
                    assert!((out.torque_i[1] + limit).abs() < 1e-12 * limit);
                    assert_eq!(out.torque_i[0], 0.0);
                    assert!((out.torque_j[1] - limit).abs() < 1e-12 * limit);
                }
            }
            assert!(saturated_at.is_some(), "compat {compat}");
        }
    }

    /// Separating resets the history (the caller's job) and a torsional spin has no
    /// rolling torque in the LIGGGHTS flavour (torsion removed) but does in the seed's.
    #[test]
    fn torsion_is_resisted_only_in_the_seed_flavour() {
        let c = ContactParams::default();
        for compat in [false, true] {
            let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, compat);
            let mut k = kin(0.0);
            k.omega_rel = [0.0, 0.0, 500.0];
            let mut h = PairHistory::default();
            let mut out = PairForces::default();
            EepaNormal.apply(&m, &k, &mut h, &mut out);
            RollingSpring.apply(&m, &k, &mut h, &mut out);
            if compat {
                assert_eq!(out.torque_i, [0.0; 3]);
            } else {
                assert!(out.torque_i[2] < 0.0 && out.torque_j[2] > 0.0);
            }
        }
    }
}
