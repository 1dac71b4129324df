//! Velocity Verlet (kick–drift–kick, symplectic for conservative forces) for rigid bodies.
//!
//! Translation: `v ← v + F/m·Δt/2; x ← x + v·Δt; (forces); v ← v + F/m·Δt/2`.
//! Rotation: the lab-frame angular momentum L takes the same half kicks with the
//! torque; the orientation is advanced with the body-frame angular velocity
//! `ω_b = I⁻¹ R(q)ᵀ L` evaluated at the half-step orientation (explicit midpoint,
//! second order): `q_½ = q ⊗ exp(ω_b(q)·Δt/2)`, `q' = q ⊗ exp(ω_b(q_½)·Δt)`. A free
//! body therefore keeps L exactly and its kinetic energy to O(Δt²) without drift
//! (tested in `tests/dem_engine.rs`). Spheres skip the orientation update (isotropic).

use super::bodies::Bodies;
use super::periodic::PeriodicBox;
use super::vec3::{add, axpy, cross, qexp, qmul, qnormalize, rotate, rotate_inv, scale};

/// Half kick of velocities and angular momenta with the current forces and torques.
pub fn kick(b: &mut Bodies, half_dt: f64) {
    let mut f = KickFactors::default();
    f.update(b, half_dt);
    kick_with(b, &f);
}

/// The per-body factors Δt/2 / m of a half kick, kept from step to step (a division per
/// body and half step otherwise; the factors are the same numbers, so [`kick_with`]
/// gives bit-identical velocities to [`kick`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KickFactors {
    half_dt: f64,
    dv: Vec<f64>,
}

impl KickFactors {
    /// Recompute the factors when the half step or the bodies changed.
    pub fn update(&mut self, b: &Bodies, half_dt: f64) {
        if self.half_dt != half_dt || self.dv.len() != b.n_bodies() {
            self.half_dt = half_dt;
            self.dv = b.mass.iter().map(|m| half_dt / m).collect();
        }
    }
}

/// [`kick`] with the factors of [`KickFactors::update`].
///
/// Three passes (velocities, angular momenta, ω) rather than one: in one pass the
/// compiler spilled L to the stack with scalar stores and re-read it with one wide load,
/// which stalls store forwarding (~15 % of a sphere-deck step went there). The
/// arithmetic is the same, so are the bits.
pub fn kick_with(b: &mut Bodies, f: &KickFactors) {
    let half_dt = f.half_dt;
    for ((v, &dv), fk) in b.vel.iter_mut().zip(&f.dv).zip(&b.force) {
        *v = axpy(*v, dv, *fk);
    }
    for (l, t) in b.angmom.iter_mut().zip(&b.torque) {
        *l = axpy(*l, half_dt, *t);
    }
    for k in 0..b.n_bodies() {
        // Each branch stores its own result (a merged `if` value went through the stack).
        if b.clump[k] {
            let w = b.omega_of(k, b.quat[k], b.angmom[k]);
            b.omega[k] = w;
        } else {
            let (l, s) = (b.angmom[k], b.inv_inertia0[k]);
            let w = &mut b.omega[k];
            w[0] = l[0] * s;
            w[1] = l[1] * s;
            w[2] = l[2] * s;
        }
    }
}

/// Drift positions and orientations by `dt`, then refresh the spheres.
pub fn drift(b: &mut Bodies, dt: f64, pbox: &PeriodicBox) {
    for k in 0..b.n_bodies() {
        b.pos[k] = pbox.wrap(axpy(b.pos[k], dt, b.vel[k]));
        if b.clump[k] {
            let l = b.angmom[k];
            let i = b.inertia[k];
            let wb = |q| {
                let lb = rotate_inv(q, l);
                [lb[0] / i[0], lb[1] / i[1], lb[2] / i[2]]
            };
            let q = b.quat[k];
            let qh = qnormalize(qmul(q, qexp(scale(wb(q), 0.5 * dt))));
            b.quat[k] = qnormalize(qmul(q, qexp(scale(wb(qh), dt))));
            // A sphere's ω = L/I does not change in a drift (L and I are fixed).
            b.omega[k] = b.omega_of(k, b.quat[k], b.angmom[k]);
        }
    }
    refresh_atoms(b, pbox);
}

/// Sphere positions, lever arms and centre velocities from their bodies.
pub fn refresh_atoms(b: &mut Bodies, pbox: &PeriodicBox) {
    for k in 0..b.n_bodies() {
        let (s, n) = b.atoms[k];
        let (pos, vel, w) = (b.pos[k], b.vel[k], b.omega[k]);
        // Two copies of the same three lines so that neither merges `arm` through memory.
        if b.clump[k] {
            for a in s as usize..(s + n) as usize {
                let arm = rotate(b.quat[k], b.aoffset[a]);
                b.aarm[a] = arm;
                b.apos[a] = pbox.wrap(add(pos, arm));
                b.avel[a] = add(vel, cross(w, arm));
            }
        } else {
            for a in s as usize..(s + n) as usize {
                let arm = [0.0; 3];
                b.aarm[a] = arm;
                b.apos[a] = pbox.wrap(add(pos, arm));
                b.avel[a] = add(vel, cross(w, arm));
            }
        }
    }
}
