//! Darcy permeability from a solved flow field (seed eq. 22).
//!
//! The velocity is the superficial one: the volumetric flow rate over the full
//! cross-section (pore and solid), averaged over all face layers along the flow
//! direction (incompressibility makes every layer carry the same flux; averaging
//! removes the solver's residual imbalance).
//!
//! - Periodic drive by a mean pressure gradient `G` (Pa/m): `K = μ·U_s / G`.
//! - Inlet-outlet: `K = μ·U_s·L / Δp` with `Δp` measured between two interior
//!   planes a distance `L` apart. The planes are chosen here, the same for every
//!   engine ([`interior_planes`]): `max(1, n/8)` layers inside each end of the `n`
//!   porous layers, away from the entrance and exit losses; `Δp` is the
//!   difference of the mean fluid-cell pressures of the two planes.

use crate::model::{FlowBoundary, FlowField};

/// Darcy permeability (m²) of `field` along its flow direction, superficial velocity.
///
/// Returns 0 when the field carries no flow (no fluid cells) and NaN when the
/// drive recorded in the field is zero (a solver that did not report its drive).
pub fn darcy(field: &FlowField) -> f64 {
    if !field.fluid.iter().any(|f| *f) {
        return 0.0;
    }
    let u_s = field.superficial_velocity_m_s();
    match &field.boundary {
        FlowBoundary::Periodic {
            pressure_gradient_pa_m,
        } => field.viscosity_pa_s * u_s / pressure_gradient_pa_m,
        FlowBoundary::InletOutlet {
            pressure_drop_pa,
            measured_length_m,
            reservoir_voxels,
            ..
        } => match interior_pressure_drop(field, *reservoir_voxels) {
            Some((dp, l)) => field.viscosity_pa_s * u_s * l / dp,
            None => field.viscosity_pa_s * u_s * measured_length_m / pressure_drop_pa,
        },
    }
}

/// The two interior planes (cell layers along the flow axis) between which the
/// pressure drop of an inlet-outlet field is taken: `max(1, n/8)` layers inside
/// each end of the `n` porous layers that follow `reservoir` open layers.
pub fn interior_planes(layers: usize, reservoir: usize) -> Option<(usize, usize)> {
    let porous = layers.checked_sub(2 * reservoir)?;
    if porous < 3 {
        return None;
    }
    let margin = (porous / 8).max(1).min(porous.saturating_sub(2) / 2);
    Some((reservoir + margin, reservoir + porous - 1 - margin))
}

/// `(Δp, L)` between the [`interior_planes`] from the field's cell pressures
/// (None when the field has no pressures there).
pub fn interior_pressure_drop(field: &FlowField, reservoir: usize) -> Option<(f64, f64)> {
    let a = field.direction.index();
    let (k1, k2) = interior_planes(field.shape[a], reservoir)?;
    if field.pressure_pa.len() != field.fluid.len() {
        return None;
    }
    let mean = |layer: usize| {
        let (mut s, mut n) = (0.0, 0usize);
        for (v, (&p, &f)) in field.pressure_pa.iter().zip(&field.fluid).enumerate() {
            let c = [
                v % field.shape[0],
                (v / field.shape[0]) % field.shape[1],
                v / (field.shape[0] * field.shape[1]),
            ];
            if f && c[a] == layer {
                s += p;
                n += 1;
            }
        }
        (n > 0).then(|| s / n as f64)
    };
    let dp = mean(k1)? - mean(k2)?;
    (dp.is_finite() && dp != 0.0).then(|| (dp, (k2 - k1) as f64 * field.voxel_size_m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    /// A uniform field u = U along x on an all-fluid box.
    fn uniform(shape: [usize; 3], u: f64, boundary: FlowBoundary) -> FlowField {
        FlowField::uniform(shape, [u, 0.0, 0.0], Axis::X, boundary)
    }

    #[test]
    fn periodic_darcy_is_mu_u_over_g() {
        let f = uniform(
            [4, 3, 2],
            2e-3,
            FlowBoundary::Periodic {
                pressure_gradient_pa_m: 5.0,
            },
        );
        assert!((darcy(&f) - 1e-3 * 2e-3 / 5.0).abs() < 1e-18);
    }

    #[test]
    fn inlet_outlet_darcy_uses_measured_length() {
        let f = uniform(
            [4, 3, 2],
            2e-3,
            FlowBoundary::InletOutlet {
                inlet_velocity_m_s: 2e-3,
                reservoir_voxels: 0,
                pressure_drop_pa: 10.0,
                measured_length_m: 3e-6,
            },
        );
        assert!((darcy(&f) - 1e-3 * 2e-3 * 3e-6 / 10.0).abs() < 1e-22);
    }

    #[test]
    fn half_blocked_section_halves_superficial_velocity() {
        // Only half of the y columns carry flow: U_s is half the pore velocity.
        let mut f = uniform(
            [4, 2, 1],
            1.0,
            FlowBoundary::Periodic {
                pressure_gradient_pa_m: 1.0,
            },
        );
        let s = f.face_shape(Axis::X);
        for i in 0..s[0] {
            let idx = f.face_index(Axis::X, i, 1, 0);
            f.face_velocity_m_s[0][idx] = 0.0;
        }
        assert!((darcy(&f) - 0.5e-3).abs() < 1e-15);
    }
}
