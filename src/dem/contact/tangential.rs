//! Tangential spring–dashpot with history and Coulomb limit, seed eq. 7–10.
//!
//! Seed flavour (default): the spring force is incremental,
//! `f_ts = f_ts⁽ⁿ⁻¹⁾ − k_t v_t Δt` (eq. 7), with `k_t = 8 ξ G* √(R* δ)` (eq. 8; the seed
//! prints `√(R* δⁿ)`, which is not a stiffness for n = 1.5 — calsim uses the
//! dimensionally consistent Mindlin form `√(R* δ)`, ξ = 0.4). The stored force is
//! rotated into the current tangent plane each step, keeping its magnitude. Damping
//! `f_td = −β_t v_t` with `β_t = √(4 m* k_t / (1 + (π/ln e)²))` (eq. 9). Coulomb limit
//! `f_cr = μ |f_hys + k_adh δˣ − f0|` (eq. 10): when `|f_ts| > f_cr` the spring force is
//! scaled to `f_cr` and the dashpot is dropped (sliding).
//!
//! LIGGGHTS flavour (`tangential_model_history.h`): the history is a displacement,
//! `s ← s + v_t Δt`, projected onto the tangent plane (magnitude not kept);
//! `F_t = −k_t s` with `k_t = 8 G* √(R* δ)` (no ξ); limit `μ |F_n|` with F_n the full
//! normal force; no tangential dashpot, because the LIGGGHTS engine's decks set
//! `tangential_damping off` (LIGGGHTS would use the normal `gamman`, which is
//! unstable at its 1e-10 s step: the rotational inertia makes the tangential
//! effective mass 2/7 of m*). An earlier version applied `−γ_n v_t` here: that was
//! not what the decks run and made the compat runs blow up at LIGGGHTS' step.

use super::{ContactKinematics, ContactModel, PairForces, PairHistory, PairMaterial};
use crate::dem::vec3::{add, axpy, cross, dot, norm, scale, tangential};

/// The tangential unit.
#[derive(Debug, Clone, Copy, Default)]
pub struct TangentialSpring;

impl ContactModel for TangentialSpring {
    fn name(&self) -> &'static str {
        "history"
    }

    #[inline]
    fn apply(
        &self,
        m: &PairMaterial,
        k: &ContactKinematics,
        h: &mut PairHistory,
        out: &mut PairForces,
    ) {
        let n = k.normal;
        let vt = tangential(k.v_rel, n);
        let sqrt_rd = (k.r_eff * k.overlap).sqrt();
        let ft = if !m.compat {
            let kt = 8.0 * m.tangential_multiplier * m.g_star * sqrt_rd;
            // Rotate the stored spring force into the current tangent plane, keeping |f_ts|.
            let old = h.shear;
            let old_mag = norm(old);
            let mut fs = tangential(old, n);
            let proj = norm(fs);
            if proj > 0.0 {
                fs = scale(fs, old_mag / proj);
            }
            fs = axpy(fs, -kt * k.dt, vt);
            let beta_t = m.damping_factor() * (k.m_eff * kt).sqrt();
            let f_cr = m.friction * (out.f_hys + out.f_adh - m.f0_n).abs();
            let fs_mag = norm(fs);
            if fs_mag > f_cr {
                fs = if fs_mag > 0.0 {
                    scale(fs, f_cr / fs_mag)
                } else {
                    fs
                };
                h.shear = fs;
                fs
            } else {
                h.shear = fs;
                axpy(fs, -beta_t, vt)
            }
        } else {
            let kt = 8.0 * m.g_star * sqrt_rd;
            let mut s = axpy(h.shear, k.dt, vt);
            s = axpy(s, -dot(s, n), n);
            let shrmag = norm(s);
            let mut f = scale(s, -kt);
            let ft_shear = kt * shrmag;
            let ft_friction = m.friction * out.normal_force.abs();
            if ft_shear > ft_friction {
                if shrmag != 0.0 {
                    f = scale(f, ft_friction / ft_shear);
                    s = scale(f, -1.0 / kt);
                } else {
                    f = [0.0; 3];
                }
            }
            h.shear = s;
            f
        };
        out.force_i = add(out.force_i, ft);
        // Contact point at −lever_i·n from i's centre and +lever_j·n from j's; j feels −ft.
        let t = cross(n, ft);
        out.torque_i = axpy(out.torque_i, -k.lever_i, t);
        out.torque_j = axpy(out.torque_j, -k.lever_j, t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::contact::EepaNormal;
    use crate::dem::params::{ContactParams, Material};

    fn setup(compat: bool) -> (PairMaterial, ContactKinematics) {
        let c = ContactParams::default();
        let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, compat);
        let k = ContactKinematics {
            overlap: 20e-9,
            normal: [0.0, 0.0, 1.0],
            r_eff: 2.5e-6,
            m_eff: 1.2e-12,
            lever_i: 5e-6,
            lever_j: 5e-6,
            v_rel: [1e-3, 0.0, 0.0],
            omega_rel: [0.0; 3],
            dt: 1e-9,
        };
        (m, k)
    }

    /// Constant sliding velocity: the spring force grows by k_t v_t Δt per step (eq. 7–8)
    /// until it reaches the Coulomb limit μ·f_hys (eq. 10), then stays there.
    #[test]
    fn spring_grows_linearly_then_saturates_at_coulomb() {
        for compat in [false, true] {
            let (m, k) = setup(compat);
            let mut h = PairHistory::default();
            let kt = 8.0 * if compat { 1.0 } else { 0.4 } * m.g_star * (k.r_eff * k.overlap).sqrt();
            let mut last = 0.0;
            let mut saturated = false;
            for step in 1..=20000 {
                let mut out = PairForces::default();
                EepaNormal.apply(&m, &k, &mut h, &mut out);
                TangentialSpring.apply(&m, &k, &mut h, &mut out);
                let spring = norm(h.shear) * if compat { kt } else { 1.0 };
                let limit = m.friction * out.f_hys;
                if !saturated && spring < limit * (1.0 - 1e-12) {
                    let expect = kt * 1e-3 * 1e-9 * step as f64;
                    assert!((spring / expect - 1.0).abs() < 1e-9, "step {step}");
                } else {
                    saturated = true;
                    assert!((spring / limit - 1.0).abs() < 1e-12);
                    // Sliding: no dashpot, force opposes the motion at μ·F_n.
                    assert!((out.force_i[0] + limit).abs() < 1e-12 * limit);
                }
                last = spring;
            }
            assert!(saturated && last > 0.0);
        }
    }

    /// Torques: both spheres get −lever·(n × F_t).
    #[test]
    fn torques_have_the_lever_sign() {
        let (m, k) = setup(false);
        let mut h = PairHistory::default();
        let mut out = PairForces::default();
        EepaNormal.apply(&m, &k, &mut h, &mut out);
        TangentialSpring.apply(&m, &k, &mut h, &mut out);
        // F_t on i is along −x, n = +z: n × F_t = −y·|F|; torque_i = +lever·|F| ŷ.
        assert!(out.force_i[0] < 0.0);
        assert!(out.torque_i[1] > 0.0 && out.torque_j[1] > 0.0);
        assert!((out.torque_i[1] + 5e-6 * out.force_i[0]).abs() < 1e-20);
    }
}
