//! The plates: a fixed aluminium bottom plate and a steel top plate moving down at
//! constant speed (seed section 2.2). A plate is an infinite plane; a sphere touching
//! it gets the same contact units as a particle pair with R* = R_i and m* = the
//! sphere's body mass, using the plate's material.

use super::contact::{
    self, ContactKinematics, PairConstants, PairForces, PairHistory, PairMaterial,
};
use super::vec3::{add, cross, scale, V3};

/// Which plate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plate {
    Bottom,
    Top,
}

/// The two plates' state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plates {
    /// z of the bottom plate's surface.
    pub bottom_z: f64,
    /// z of the top plate's surface.
    pub top_z: f64,
    /// Top plate's velocity along z (negative = moving down).
    pub top_vz: f64,
    pub bottom_material: PairMaterial,
    pub top_material: PairMaterial,
}

impl Plates {
    /// Contact of a sphere (centre `x`, radius `r`, centre velocity `v`, body angular
    /// velocity `w`, body mass `mass`) with one plate; `None` when not touching (the
    /// caller then resets the history).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn contact(
        &self,
        plate: Plate,
        x: V3,
        r: f64,
        v: V3,
        w: V3,
        mass: f64,
        dt: f64,
        h: &mut PairHistory,
    ) -> Option<PairForces> {
        let mat = match plate {
            Plate::Bottom => &self.bottom_material,
            Plate::Top => &self.top_material,
        };
        self.contact_with(plate, x, r, v, w, dt, &PairConstants::new(mat, r, mass), h)
    }

    /// [`Plates::contact`] with the sphere's constants against this plate computed
    /// beforehand (`c` = `PairConstants::new(plate material, r, mass)`: bit-identical).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn contact_with(
        &self,
        plate: Plate,
        x: V3,
        r: f64,
        v: V3,
        w: V3,
        dt: f64,
        c: &PairConstants,
        h: &mut PairHistory,
    ) -> Option<PairForces> {
        let (gap, normal, wall_v, mat) = match plate {
            Plate::Bottom => (
                x[2] - self.bottom_z,
                [0.0, 0.0, 1.0],
                [0.0; 3],
                &self.bottom_material,
            ),
            Plate::Top => (
                self.top_z - x[2],
                [0.0, 0.0, -1.0],
                [0.0, 0.0, self.top_vz],
                &self.top_material,
            ),
        };
        let overlap = r - gap;
        if overlap <= 0.0 {
            *h = PairHistory::default();
            return None;
        }
        // The contact point is r − δ from the centre; LIGGGHTS 3.8 takes r − δ/2 for a
        // wall as for a pair (`surface_model_default.h`: `cr = radi − 0.5·deltan`, the
        // lever of the tangential velocity and torque), so compat mode does too (measured
        // on the 6c bed at 10 %, where plate overlaps reach a tenth of a sub-sphere's
        // radius: the body torques then match, docs/dem.md).
        let lever = if mat.compat {
            r - 0.5 * overlap
        } else {
            r - overlap
        };
        // Velocity of the sphere's contact point (at −lever·n from its centre).
        let vc = add(v, cross(w, scale(normal, -lever)));
        let k = ContactKinematics {
            overlap,
            normal,
            r_eff: c.r_eff,
            m_eff: c.m_eff,
            lever_i: lever,
            lever_j: 0.0,
            v_rel: [vc[0] - wall_v[0], vc[1] - wall_v[1], vc[2] - wall_v[2]],
            omega_rel: w,
            dt,
        };
        Some(contact::evaluate_with(mat, &k, c, h))
    }
}
