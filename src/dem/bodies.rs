//! Rigid bodies and their spheres, stored as structures of arrays.
//!
//! Every particle is a rigid body: a sphere is a body with one sphere at its centre,
//! an ellipsoid is a clump of sub-spheres ([`crate::model::ClumpLayout`], the layout
//! both DEM engines share). Bodies carry the dynamics (centre of mass, velocity,
//! orientation quaternion, angular momentum, principal inertia); spheres ("atoms")
//! carry the geometry that contacts see, refreshed from their body each step.

use super::vec3::{add, cross, rotate, rotate_inv, scale, Quat, V3};
use crate::model::ClumpLayout;

/// The shape of one kind of particle, in its body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    /// (offset in the body frame, radius) of each sphere.
    pub spheres: Vec<(V3, f64)>,
    /// Solid volume (mass = density × volume).
    pub volume_m3: f64,
    /// Principal moments of inertia per unit density, body axes.
    pub inertia_per_density_m5: V3,
    /// Ellipsoid semi-axes (long, short, short); for a sphere (r, r, r).
    pub semi_axes_m: V3,
    /// Radius of the bounding sphere about the centre of mass.
    pub bounding_radius_m: f64,
    /// A multi-sphere clump (reported in `Packing::bodies`).
    pub clump: bool,
}

impl Template {
    /// A single sphere of diameter `d`.
    pub fn sphere(d: f64) -> Template {
        let r = 0.5 * d;
        let v = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let i = 0.4 * v * r * r;
        Template {
            spheres: vec![([0.0; 3], r)],
            volume_m3: v,
            inertia_per_density_m5: [i; 3],
            semi_axes_m: [r; 3],
            bounding_radius_m: r,
            clump: false,
        }
    }

    /// A clump from the shared layout.
    pub fn clump(layout: &ClumpLayout) -> Template {
        Template {
            spheres: layout
                .spheres
                .iter()
                .map(|s| (s.offset_m, s.radius_m))
                .collect(),
            volume_m3: layout.clump_volume_m3,
            inertia_per_density_m5: layout.inertia_per_density_m5,
            semi_axes_m: layout.semi_axes_m,
            bounding_radius_m: layout.bounding_radius_m(),
            clump: true,
        }
    }
}

/// All bodies and their spheres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bodies {
    // --- per body ---
    pub pos: Vec<V3>,
    pub vel: Vec<V3>,
    pub quat: Vec<Quat>,
    /// Angular momentum in the lab frame.
    pub angmom: Vec<V3>,
    /// Angular velocity in the lab frame (derived from `angmom` and `quat`).
    pub omega: Vec<V3>,
    pub mass: Vec<f64>,
    /// Principal moments of inertia (body axes).
    pub inertia: Vec<V3>,
    /// 1 / inertia[0] (a sphere's ω = L / I, computed once instead of every half step).
    pub inv_inertia0: Vec<f64>,
    /// First sphere index and number of spheres.
    pub atoms: Vec<(u32, u32)>,
    pub clump: Vec<bool>,
    pub semi_axes: Vec<V3>,
    pub force: Vec<V3>,
    pub torque: Vec<V3>,
    // --- per sphere ---
    pub apos: Vec<V3>,
    /// Velocity of the sphere's centre.
    pub avel: Vec<V3>,
    pub arad: Vec<f64>,
    pub abody: Vec<u32>,
    /// Offset from the body's centre of mass in the body frame.
    pub aoffset: Vec<V3>,
    /// The same offset in the lab frame (unwrapped: the lever arm for torques).
    pub aarm: Vec<V3>,
}

impl Bodies {
    pub fn n_bodies(&self) -> usize {
        self.pos.len()
    }
    pub fn n_atoms(&self) -> usize {
        self.apos.len()
    }

    /// Add one body of shape `t` with density `rho`; returns its index.
    pub fn push(
        &mut self,
        t: &Template,
        rho: f64,
        pos: V3,
        quat: Quat,
        vel: V3,
        omega: V3,
    ) -> usize {
        let b = self.pos.len();
        let inertia = scale(t.inertia_per_density_m5, rho);
        self.pos.push(pos);
        self.vel.push(vel);
        self.quat.push(quat);
        // L = R I Rᵀ ω.
        let wb = rotate_inv(quat, omega);
        let lb = [inertia[0] * wb[0], inertia[1] * wb[1], inertia[2] * wb[2]];
        self.angmom.push(rotate(quat, lb));
        self.omega.push(omega);
        self.mass.push(rho * t.volume_m3);
        self.inertia.push(inertia);
        self.inv_inertia0.push(1.0 / inertia[0]);
        self.atoms
            .push((self.apos.len() as u32, t.spheres.len() as u32));
        self.clump.push(t.clump);
        self.semi_axes.push(t.semi_axes_m);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        for &(off, r) in &t.spheres {
            let arm = rotate(quat, off);
            self.apos.push(add(pos, arm));
            self.avel.push(add(vel, cross(omega, arm)));
            self.arad.push(r);
            self.abody.push(b as u32);
            self.aoffset.push(off);
            self.aarm.push(arm);
        }
        b
    }

    /// ω = R I⁻¹ Rᵀ L for body `b` with orientation `q`.
    #[inline]
    pub fn omega_of(&self, b: usize, q: Quat, l: V3) -> V3 {
        let i = self.inertia[b];
        if !self.clump[b] {
            return scale(l, self.inv_inertia0[b]);
        }
        let lb = rotate_inv(q, l);
        rotate(q, [lb[0] / i[0], lb[1] / i[1], lb[2] / i[2]])
    }

    /// Translational plus rotational kinetic energy.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.n_bodies())
            .map(|b| {
                let v = self.vel[b];
                0.5 * self.mass[b] * super::vec3::dot(v, v)
                    + 0.5 * super::vec3::dot(self.omega[b], self.angmom[b])
            })
            .sum()
    }
}
