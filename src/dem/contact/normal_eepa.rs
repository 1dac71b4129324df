//! EEPA normal force (Edinburgh elasto-plastic adhesive), seed eq. 3–6.
//!
//! Seed flavour (default):
//!
//! ```text
//! f_hys = f0 + k1 δⁿ                  if k2(δⁿ − δ_pⁿ) ≥ k1 δⁿ           (loading; δ_pⁿ ← (1 − k1/k2) δⁿ)
//!       = f0 + k2(δⁿ − δ_pⁿ)          if k1 δⁿ > k2(δⁿ − δ_pⁿ) > −k_adh δˣ  (unloading / reloading)
//!       = f0 − k_adh δˣ               otherwise                          (adhesive)        eq. 4
//! k1 = 4/3 √R* E*,  k2 = k1 / (1 − λ_p)
//! f_nd = −β_n v_n,  β_n = √(4 m* k / (1 + (π/ln e)²))                                       eq. 5
//! F_n = max(f_hys + f_nd, min(0, f0 − k_adh δˣ)) n                                         eq. 3
//! ```
//!
//! The floor on F_n is calsim's: eq. 3 read literally lets the dashpot of a separating
//! contact (v_n > 0) pull the surfaces together although eq. 4 has no adhesion there.
//! The total is therefore never more attractive than the adhesive branch of eq. 4
//! (0 with k_adh = f0 = 0), as LIGGGHTS' `limitForce` clips it at 0.
//!
//! The seed writes `k1` inside eq. 5, but k1 has units N/m^1.5; a dashpot needs a
//! linear stiffness. calsim uses the tangent stiffness of the loading branch,
//! `k = dF/dδ = n k1 δⁿ⁻¹` (= 2E*√(R*δ) for n = 1.5, the Hertz–Mindlin normal
//! stiffness), which gives the stated restitution for a Hertzian impact.
//!
//! LIGGGHTS flavour (`normal_model_edinburgh.h`, LIGGGHTS-PUBLIC 3.8, the two decks
//! the LIGGGHTS engine writes). With k_adh > 0: `fixKc on limitForce off`, history
//! `deltaMax`; `fTmp = k2(δⁿ − deltaMaxⁿ) + k1 deltaMaxⁿ`; loading `k1 δⁿ` when
//! `fTmp ≥ k1 δⁿ`, else `fTmp` while above `−k_adh δˣ`, else `−k_adh δˣ` with
//! `deltaMax ← (k2 + k_adh)/(k2 − k1)·δ` (a length, as LIGGGHTS writes it). With
//! k_adh = 0: `fixKc off limitForce on` and zero surface energy, history
//! `δ_p,max = max λδ`, λ = (1 − k1/k2)^(1/n), the previous overlap restarting δ_p,max
//! when the overlap grows out of the zero-force region.
//! damping `γ_n = √(4 m* k1 / (1 + (π/ln e)²))` — k1 used as a linear stiffness,
//! which over-damps by √(k1 / (n k1 δⁿ⁻¹)) ≈ 70× at δ ≈ 10 nm; `F = −γ_n v_n + F_c + f0`,
//! clipped at 0 when negative and there is no adhesion (`limitForce`).

use super::{
    pow_n, ContactKinematics, ContactModel, PairConstants, PairForces, PairHistory, PairMaterial,
};
use crate::dem::vec3::scale;

/// The EEPA normal unit.
#[derive(Debug, Clone, Copy, Default)]
pub struct EepaNormal;

impl EepaNormal {
    /// Hysteretic spring force of eq. 4 (seed flavour) for overlap `delta`, updating
    /// the plastic overlap `dp_n` (= δ_pⁿ). Returns (f_hys, k_adh·δˣ).
    #[inline]
    pub fn hysteretic(m: &PairMaterial, r_eff: f64, delta: f64, dp_n: &mut f64) -> (f64, f64) {
        Self::hysteretic_k1(m, m.k1(r_eff), delta, dp_n)
    }

    /// [`EepaNormal::hysteretic`] with k1 given (the pair's [`PairConstants::k1`]).
    #[inline]
    pub fn hysteretic_k1(m: &PairMaterial, k1: f64, delta: f64, dp_n: &mut f64) -> (f64, f64) {
        let k2 = k1 * m.k2_over_k1;
        let dn = pow_n(delta, m.exponent);
        let adh = if m.kadh_over_k1 == 0.0 {
            0.0
        } else {
            m.kadh_over_k1 * k1 * pow_n(delta, m.adhesion_exponent)
        };
        let trial = k2 * (dn - *dp_n);
        let f = if trial >= k1 * dn {
            *dp_n = dn * (1.0 - k1 / k2);
            k1 * dn
        } else if trial > -adh {
            trial
        } else {
            -adh
        };
        (m.f0_n + f, adh)
    }
}

impl ContactModel for EepaNormal {
    fn name(&self) -> &'static str {
        "edinburgh"
    }

    #[inline]
    fn apply(
        &self,
        m: &PairMaterial,
        k: &ContactKinematics,
        h: &mut PairHistory,
        out: &mut PairForces,
    ) {
        Self::apply_with(m, k, &PairConstants::new(m, k.r_eff, k.m_eff), h, out);
    }
}

impl EepaNormal {
    /// [`ContactModel::apply`] with the pair's constants (k1, and γ_n of the LIGGGHTS
    /// flavour) computed beforehand; `c` must be `PairConstants::new(m, k.r_eff, k.m_eff)`.
    #[inline]
    pub fn apply_with(
        m: &PairMaterial,
        k: &ContactKinematics,
        c: &PairConstants,
        h: &mut PairHistory,
        out: &mut PairForces,
    ) {
        let delta = k.overlap;
        let vn = crate::dem::vec3::dot(k.v_rel, k.normal);
        let k1 = c.k1;
        let (f_hys, f_adh, gamma_n, fn_total) = if !m.compat {
            let fac = m.damping_factor();
            let (f_hys, f_adh) = Self::hysteretic_k1(m, k1, delta, &mut h.plastic);
            let k_lin = m.exponent * k1 * pow_n(delta, m.exponent - 1.0);
            let beta = fac * (k.m_eff * k_lin).sqrt();
            // The dashpot may not pull harder than the adhesion model does: the total is
            // floored at the adhesive branch's force f0 − k_adh δˣ (0 without adhesion),
            // so a separating contact without adhesion never attracts (LIGGGHTS'
            // `limitForce`, generalised to the adhesive branch).
            let floor = (m.f0_n - f_adh).min(0.0);
            (f_hys, f_adh, beta, (f_hys - beta * vn).max(floor))
        } else {
            let k2 = k1 * m.k2_over_k1;
            let k_adh = m.kadh_over_k1 * k1;
            let dn = pow_n(delta, m.exponent);
            let dc = if k_adh == 0.0 {
                0.0
            } else {
                pow_n(delta, m.adhesion_exponent)
            };
            let f_c = if k_adh > 0.0 {
                // `fixKc on` (constant k_adh), as LIGGGHTS writes it.
                if delta > h.plastic {
                    h.plastic = delta;
                }
                let dmax_e = pow_n(h.plastic, m.exponent);
                let f_tmp = k2 * (dn - dmax_e) + k1 * dmax_e;
                if f_tmp >= k1 * dn {
                    k1 * dn
                } else if f_tmp > -k_adh * dc {
                    f_tmp
                } else {
                    h.plastic = (k2 + k_adh) / (k2 - k1) * delta;
                    -k_adh * dc
                }
            } else {
                // `fixKc off` with zero surface energy (k_adh = 0): history[0] is the
                // largest λδ with λ = (1 − k1/k2)^(1/n); when the overlap grows again
                // from the zero-force region the plastic overlap restarts at the
                // previous overlap (LIGGGHTS' `count_flag = 1` recalculation).
                let lambda = m.plastic_lambda;
                let dp = lambda * delta;
                if dp > h.plastic {
                    h.plastic = dp;
                }
                let mut restarted = false;
                let f = loop {
                    let f_tmp = k2 * (dn - pow_n(h.plastic, m.exponent));
                    if f_tmp >= k1 * dn {
                        break k1 * dn;
                    }
                    if f_tmp > 0.0 {
                        break f_tmp;
                    }
                    if delta > h.prev && !restarted {
                        h.plastic = h.prev;
                        restarted = true;
                        continue;
                    }
                    break 0.0;
                };
                h.prev = delta;
                f
            };
            let gamma = c.gamma_k1;
            let mut f = -gamma * vn + f_c + m.f0_n;
            // limitForce: only in the k_adh = 0 deck (the LIGGGHTS engine's choice).
            if f < 0.0 && k_adh == 0.0 && m.f0_n == 0.0 {
                f = 0.0;
            }
            (f_c + m.f0_n, k_adh * dc, gamma, f)
        };
        out.normal_force = fn_total;
        out.f_hys = f_hys;
        out.f_adh = f_adh;
        out.kn = k1;
        out.gamma_n = gamma_n;
        out.force_i = scale(k.normal, fn_total);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::params::{ContactParams, Material};

    fn material(compat: bool, lambda_p: f64, kadh: f64) -> PairMaterial {
        let c = ContactParams {
            plasticity_ratio: lambda_p,
            adhesion_stiffness_ratio: kadh,
            restitution: 1.0,
            ..ContactParams::default()
        };
        PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, compat)
    }

    fn kin(delta: f64, vn: f64) -> ContactKinematics {
        ContactKinematics {
            overlap: delta,
            normal: [0.0, 0.0, 1.0],
            r_eff: 2.5e-6,
            m_eff: 1.2e-12,
            lever_i: 5e-6,
            lever_j: 5e-6,
            v_rel: [0.0, 0.0, vn],
            omega_rel: [0.0; 3],
            dt: 1e-9,
        }
    }

    /// Quasi-static load to δ_max, unload to 0: every point on the closed-form eq. 4 curve.
    #[test]
    fn loading_unloading_adhesive_branches_follow_eq4() {
        for (compat, kadh) in [(false, 0.3), (false, 0.0), (true, 0.0), (true, 0.3)] {
            let m = material(compat, 0.8, kadh);
            let r: f64 = 2.5e-6;
            let k1 = 4.0 / 3.0 * r.sqrt() * m.e_star;
            let k2 = 5.0 * k1;
            let dmax = 40e-9;
            let mut h = PairHistory::default();
            let steps = 400;
            for i in 1..=steps {
                let d = dmax * i as f64 / steps as f64;
                let mut out = PairForces::default();
                EepaNormal.apply(&m, &kin(d, 0.0), &mut h, &mut out);
                let expect = k1 * d.powf(1.5);
                assert!((out.normal_force / expect - 1.0).abs() < 1e-12, "load {d}");
            }
            let dp_n = (1.0 - k1 / k2) * dmax.powf(1.5);
            for i in (1..steps).rev() {
                let d = dmax * i as f64 / steps as f64;
                let mut out = PairForces::default();
                EepaNormal.apply(&m, &kin(d, 0.0), &mut h, &mut out);
                let unload = k2 * (d.powf(1.5) - dp_n);
                let adh = kadh * k1 * d.powf(1.5);
                // LIGGGHTS clips at 0 (limitForce) only in its k_adh = 0 deck.
                let expect = if compat && kadh == 0.0 {
                    unload.max(0.0)
                } else {
                    unload.max(-adh)
                };
                let tol = 1e-9 * k1 * dmax.powf(1.5);
                assert!(
                    (out.normal_force - expect).abs() < tol,
                    "compat {compat} unload {d}: {} vs {expect}",
                    out.normal_force
                );
            }
        }
    }

    /// Reloading below the previous maximum follows the unloading line, then rejoins k1·δⁿ.
    #[test]
    fn reloading_rejoins_the_virgin_curve() {
        let m = material(false, 0.5, 0.0);
        let mut h = PairHistory::default();
        let mut f = |d: f64| {
            let mut out = PairForces::default();
            EepaNormal.apply(&m, &kin(d, 0.0), &mut h, &mut out);
            out.normal_force
        };
        let k1 = m.k1(2.5e-6);
        f(30e-9);
        let a = f(20e-9);
        let b = f(25e-9);
        let c = f(40e-9);
        let dp_n = 0.5 * 30e-9f64.powf(1.5);
        assert!((a - 2.0 * k1 * (20e-9f64.powf(1.5) - dp_n)).abs() < 1e-9 * a.abs().max(1e-12));
        assert!((b - 2.0 * k1 * (25e-9f64.powf(1.5) - dp_n)).abs() < 1e-9 * b);
        assert!((c - k1 * 40e-9f64.powf(1.5)).abs() < 1e-12 * c);
    }

    /// A separating contact without adhesion never attracts: the dashpot pull is clipped
    /// at 0 (k_adh = f0 = 0); with adhesion it is clipped at the adhesive branch.
    #[test]
    fn separating_dashpot_never_pulls_beyond_the_adhesion_model() {
        let c = ContactParams::default();
        let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, false);
        let delta = 5e-9;
        // Unload from 40 nm so that f_hys is small but positive, then separate fast.
        let mut h = PairHistory::default();
        let mut out = PairForces::default();
        EepaNormal.apply(&m, &kin(40e-9, 0.0), &mut h, &mut out);
        let mut fast = PairForces::default();
        EepaNormal.apply(&m, &kin(delta, 10.0), &mut h, &mut fast);
        assert!(
            fast.gamma_n * 10.0 > fast.f_hys.abs(),
            "the dashpot must dominate"
        );
        assert_eq!(fast.normal_force, 0.0, "{fast:?}");
        assert_eq!(fast.force_i, [0.0; 3]);
        // Approaching, the dashpot pushes: not clipped.
        let mut slow = PairForces::default();
        EepaNormal.apply(&m, &kin(delta, -0.01), &mut h.clone(), &mut slow);
        assert!(slow.normal_force > slow.f_hys.max(0.0));
        // With adhesion (k_adh = 0.3 k1, f0 = −1 µN) the floor is the adhesive branch.
        let ca = ContactParams {
            adhesion_stiffness_ratio: 0.3,
            f0_n: -1e-6,
            ..ContactParams::default()
        };
        let ma = PairMaterial::new(&Material::NMC622, &Material::NMC622, &ca, false);
        let mut h = PairHistory::default();
        EepaNormal.apply(&ma, &kin(40e-9, 0.0), &mut h, &mut PairForces::default());
        let mut out = PairForces::default();
        EepaNormal.apply(&ma, &kin(delta, 10.0), &mut h, &mut out);
        let floor = -1e-6 - 0.3 * ma.k1(2.5e-6) * delta.powf(1.5);
        assert!(
            (out.normal_force - floor).abs() < 1e-12 * floor.abs(),
            "{} vs {floor}",
            out.normal_force
        );
    }

    /// Damping: seed flavour uses the tangent stiffness, LIGGGHTS flavour k1 itself.
    #[test]
    fn damping_coefficients_follow_eq5_and_liggghts() {
        let c = ContactParams::default();
        let delta = 10e-9;
        for compat in [false, true] {
            let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, compat);
            let k = kin(delta, -0.1);
            let mut out = PairForces::default();
            EepaNormal.apply(&m, &k, &mut PairHistory::default(), &mut out);
            let k1 = m.k1(k.r_eff);
            let le = 0.25f64.ln();
            let stiff = if compat { k1 } else { 1.5 * k1 * delta.sqrt() };
            let beta = (4.0 * k.m_eff * stiff / (1.0 + (std::f64::consts::PI / le).powi(2))).sqrt();
            assert!((out.gamma_n / beta - 1.0).abs() < 1e-12);
            assert!(
                (out.normal_force - (k1 * delta.powf(1.5) + beta * 0.1)).abs()
                    < 1e-9 * out.normal_force
            );
        }
        let seed = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, false);
        let lig = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, true);
        let (mut a, mut b) = (PairForces::default(), PairForces::default());
        EepaNormal.apply(
            &seed,
            &kin(delta, -0.1),
            &mut PairHistory::default(),
            &mut a,
        );
        EepaNormal.apply(&lig, &kin(delta, -0.1), &mut PairHistory::default(), &mut b);
        let ratio = b.gamma_n / a.gamma_n;
        assert!(
            ratio > 60.0 && ratio < 100.0,
            "LIGGGHTS over-damping ratio {ratio}"
        );
    }
}
