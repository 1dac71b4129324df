//! Rolling resistance: the constant directional torque stated after seed eq. 10,
//! `η_i = −μ_r |f_hys| s_i ω̂`, with s_i the distance from i's centre to the contact
//! point and ω̂ the unit relative angular velocity (ω_i − ω_j)/|ω_i − ω_j|. j receives
//! `+μ_r |f_hys| s_j ω̂`.
//!
//! LIGGGHTS flavour (`rolling_model_cdt.h`): magnitude `μ_r · k_n · δ · R*` (its
//! `kn·deltan`, not the EEPA force) for particle pairs and `μ_r · k_n · δ · R_i` for
//! plates (its `reff = radi`), with the torsional (normal) component removed.

use super::{ContactKinematics, ContactModel, PairForces, PairHistory, PairMaterial};
use crate::dem::vec3::{axpy, dot, norm, scale};

/// The rolling-resistance unit.
#[derive(Debug, Clone, Copy, Default)]
pub struct RollingCdt;

impl ContactModel for RollingCdt {
    fn name(&self) -> &'static str {
        "cdt"
    }

    #[inline]
    fn apply(
        &self,
        m: &PairMaterial,
        k: &ContactKinematics,
        _h: &mut PairHistory,
        out: &mut PairForces,
    ) {
        if m.rolling_friction == 0.0 {
            return;
        }
        let w = k.omega_rel;
        let wmag = norm(w);
        if wmag <= 0.0 {
            return;
        }
        if !m.compat {
            let mag = m.rolling_friction * out.f_hys.abs() / wmag;
            out.torque_i = axpy(out.torque_i, -mag * k.lever_i, w);
            out.torque_j = axpy(out.torque_j, mag * k.lever_j, w);
        } else {
            // LIGGGHTS' `reff`: R* for a pair, the sphere's radius for a wall (which is the
            // wall contact's r_eff, [`crate::dem::walls`]), not the lever r − δ.
            let mut r = scale(w, m.rolling_friction * out.kn * k.overlap * k.r_eff / wmag);
            r = axpy(r, -dot(r, k.normal), k.normal);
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

    #[test]
    fn torque_opposes_relative_rotation_with_magnitude_mu_r_f_s() {
        let c = ContactParams::default();
        let m = PairMaterial::new(&Material::NMC622, &Material::NMC622, &c, false);
        let k = ContactKinematics {
            overlap: 20e-9,
            normal: [0.0, 0.0, 1.0],
            r_eff: 2.5e-6,
            m_eff: 1.2e-12,
            lever_i: 4.99e-6,
            lever_j: 4.99e-6,
            v_rel: [0.0; 3],
            omega_rel: [0.0, 300.0, 0.0],
            dt: 1e-9,
        };
        let mut h = PairHistory::default();
        let mut out = PairForces::default();
        EepaNormal.apply(&m, &k, &mut h, &mut out);
        RollingCdt.apply(&m, &k, &mut h, &mut out);
        let expect = 0.01 * out.f_hys * 4.99e-6;
        assert!((out.torque_i[1] + expect).abs() < 1e-12 * expect);
        assert!((out.torque_j[1] - expect).abs() < 1e-12 * expect);
        assert_eq!(out.torque_i[0], 0.0);
    }
}
