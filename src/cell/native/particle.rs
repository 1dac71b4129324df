//! Radial diffusion in one spherical particle, finite volumes, backward Euler.
//!
//! ∂c/∂t = r⁻² ∂_r (r² D ∂_r c), ∂_r c = 0 at r = 0, −D ∂_r c = j/F at r = R
//! (j > 0: lithium leaves the particle). Uniform cells; the divergence uses the
//! shell volumes (r₊³ − r₋³)/3 so the scheme conserves lithium exactly; the
//! surface value is the linear extrapolation of the two outer nodes (as PyBaMM's
//! default finite-volume method, so both engines share the discretisation error).

use super::super::params::F;
use nalgebra::{DMatrix, DVector, LU};

/// One particle's mesh and its backward-Euler matrix (constant while the step is).
pub struct Particle {
    radius: f64,
    diffusivity: f64,
    /// Shell volumes / (4π).
    volume: Vec<f64>,
    /// Shell volumes / dt on the diagonal minus the diffusion operator.
    lu: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    dt: f64,
    /// Concentrations at the cell centres [mol/m³].
    pub c: DVector<f64>,
}

impl Particle {
    /// `n` cells, diffusivity `d` [m²/s], step `dt` [s], uniform initial concentration.
    pub fn new(n: usize, radius: f64, d: f64, dt: f64, c0: f64) -> Particle {
        let dr = radius / n as f64;
        let edge = |i: usize| i as f64 * dr;
        let volume: Vec<f64> = (0..n)
            .map(|i| (edge(i + 1).powi(3) - edge(i).powi(3)) / 3.0)
            .collect();
        Particle {
            lu: matrix(radius, d, &volume, dt).lu(),
            radius,
            diffusivity: d,
            volume,
            dt,
            c: DVector::from_element(n, c0),
        }
    }

    /// Change the time step (refactors the 20 × 20 matrix; the state is kept).
    pub fn set_step(&mut self, dt: f64) {
        if dt != self.dt {
            self.lu = matrix(self.radius, self.diffusivity, &self.volume, dt).lu();
            self.dt = dt;
        }
    }

    /// The state after one step with interfacial flux density `j` [A/m²].
    fn stepped(&self, j: f64) -> Option<DVector<f64>> {
        let n = self.c.len();
        let mut rhs = DVector::from_fn(n, |i, _| self.volume[i] / self.dt * self.c[i]);
        rhs[n - 1] -= self.radius * self.radius * j / F;
        self.lu.solve(&rhs)
    }

    /// Advance one step with interfacial flux density `j` [A/m²].
    pub fn step(&mut self, j: f64) {
        if let Some(x) = self.stepped(j) {
            self.c = x;
        }
    }

    /// Surface concentration one step ahead with flux `j`, the state unchanged.
    pub fn surface_after_step(&self, j: f64) -> f64 {
        self.stepped(j).map_or(f64::NAN, |x| surface_of(&x))
    }

    /// d(surface one step ahead)/dj: the step is linear in j, so the surface one
    /// step ahead is `surface_after_step(0) + surface_per_flux() j` exactly.
    pub fn surface_per_flux(&self) -> f64 {
        self.surface_after_step(1.0) - self.surface_after_step(0.0)
    }

    /// Surface concentration: linear extrapolation of the two outer nodes.
    pub fn surface(&self) -> f64 {
        surface_of(&self.c)
    }

    /// Mean concentration (volume-weighted).
    pub fn mean(&self) -> f64 {
        let v: f64 = self.volume.iter().sum();
        self.volume
            .iter()
            .zip(self.c.iter())
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / v
    }
}

/// The backward-Euler matrix: shell volumes / dt on the diagonal minus the
/// diffusion operator.
fn matrix(radius: f64, d: f64, volume: &[f64], dt: f64) -> DMatrix<f64> {
    let n = volume.len();
    let dr = radius / n as f64;
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] += volume[i] / dt;
        if i + 1 < n {
            // Flux through the edge between cells i and i+1 (area r², node spacing dr).
            let g = ((i + 1) as f64 * dr).powi(2) * d / dr;
            m[(i, i)] += g;
            m[(i, i + 1)] -= g;
            m[(i + 1, i + 1)] += g;
            m[(i + 1, i)] -= g;
        }
    }
    m
}

/// Linear extrapolation of the two outer nodes to r = R.
fn surface_of(c: &DVector<f64>) -> f64 {
    let n = c.len();
    1.5 * c[n - 1] - 0.5 * c[n - 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lithium_is_conserved_and_surface_leads() {
        let (r, d, dt, j) = (5e-6, 4e-15, 1.0, -2.0);
        let mut p = Particle::new(20, r, d, dt, 17000.0);
        for _ in 0..600 {
            p.step(j);
        }
        // Mean rises by 3 |j| t / (F R) (inflow through the surface).
        let expect = 17000.0 - 3.0 * j * 600.0 / (F * r);
        assert!(
            (p.mean() - expect).abs() < 1e-8 * expect,
            "{} vs {expect}",
            p.mean()
        );
        assert!(p.surface() > p.mean());
    }

    #[test]
    fn a_changed_step_is_the_step_of_a_particle_built_with_it() {
        let (r, d, j) = (5e-6, 4e-15, -2.0);
        let mut a = Particle::new(20, r, d, 1.0, 17000.0);
        a.step(j);
        let mut fresh = Particle::new(20, r, d, 0.25, 0.0);
        fresh.c = a.c.clone();
        a.set_step(0.25);
        a.step(j);
        fresh.step(j);
        assert!((a.c.clone() - fresh.c).amax() < 1e-9 * 17000.0);
        // Lithium balances over the mixed steps: 1.25 s of inflow.
        let expect = 17000.0 - 3.0 * j * 1.25 / (F * r);
        assert!((a.mean() - expect).abs() < 1e-8 * expect, "{}", a.mean());
    }
}
