//! Bulk transport numbers measured inside a window of z layers of a solved field.
//!
//! A bed is solved as a whole (plates as walls for flow along it, inlet-outlet through it);
//! the bulk numbers are then read in the interior layers only, so that no cut face, mirror or
//! reservoir enters the bulk value. Every direction measures the same quantity: the mean
//! (superficial) flux density inside the window over the mean driving gradient inside it.
//!
//! - Along the bed (x, y, driven periodically by a mean pressure gradient `G`): the flux
//!   through the window's part of every flow face layer, over the window's cross-section,
//!   `K = μ U_w / G` ([`window_permeability`]).
//! - Through the bed (z): the flux is the same on every plane; the gradient is the difference
//!   of the intrinsic phase averages of the pressure (Whitaker 1986) over two slabs at the
//!   window's ends, each `slab_layers` thick (one particle diameter), over the distance of
//!   their centres: `K = μ U_s / (−dp/dz)`. For a periodic medium and slabs one period thick
//!   this is exact (the periodic part of the pressure averages to the same value in both);
//!   the least-squares slope over single planes is not.
//! - [`window_hydraulic_tortuosity`]: ⟨|u|⟩/⟨u_i⟩ over the window's fluid cells.
//! - [`window_diffusive_factor`]: the diffusive tortuosity factor the same way from a solved
//!   concentration field (flux over gradient inside the window; TauFactor's ε, the window's
//!   pore fraction).
//! - [`window_connected_porosity`]: the window's fraction of percolating pore cells.
//!
//! The streamline tortuosity in a window is [`super::tracer::streamline_tortuosity_in`].

use super::permeability::interior_pressure_drop;
use crate::model::{Axis, FlowBoundary, FlowField};
use std::ops::Range;

/// Bulk permeability (m², superficial) of `field` in the z layers `window` of its grid (through
/// the bed the gradient between end slabs `slab_layers` thick); None when the window holds no
/// fluid, no flow, or no measurable gradient.
pub fn window_permeability(
    field: &FlowField,
    window: Range<usize>,
    slab_layers: usize,
) -> Option<f64> {
    let window = clamp(window, field.shape[2]);
    if window.is_empty() {
        return None;
    }
    let mu = field.viscosity_pa_s;
    if field.direction == Axis::Z {
        let u_s = field.superficial_velocity_m_s();
        let g = match field.boundary {
            FlowBoundary::Periodic {
                pressure_gradient_pa_m,
            } => pressure_gradient_pa_m,
            FlowBoundary::InletOutlet { .. } => {
                let pressure = |c: usize| field.fluid[c].then(|| field.pressure_pa[c]);
                if field.pressure_pa.len() != field.fluid.len() {
                    return None;
                }
                -slab_gradient(field.shape, &pressure, window, slab_layers)? / field.voxel_size_m
            }
        };
        return (g > 0.0 && u_s.is_finite()).then(|| mu * u_s / g);
    }
    let u_w = window_flux_density(field, window)?;
    let g = match field.boundary {
        FlowBoundary::Periodic {
            pressure_gradient_pa_m,
        } => pressure_gradient_pa_m,
        FlowBoundary::InletOutlet {
            reservoir_voxels, ..
        } => {
            let (dp, l) = interior_pressure_drop(field, reservoir_voxels)?;
            dp / l
        }
    };
    (g > 0.0).then(|| mu * u_w / g)
}

/// Mean flux density along the field's (x or y) direction through the window's part of every
/// face layer, over the window's full cross-section (pore and solid).
fn window_flux_density(field: &FlowField, window: Range<usize>) -> Option<f64> {
    let a = field.direction.index();
    let fs = field.face_shape(field.direction);
    let v = &field.face_velocity_m_s[a];
    let plane = fs[0] * fs[1];
    let cells = window.len() * plane;
    let sum: f64 = v[window.start * plane..window.end * plane].iter().sum();
    (cells > 0).then(|| sum / cells as f64)
}

/// Gradient along z (per layer) of the intrinsic average of `value` (None outside the phase)
/// between two slabs of `slab` layers at the ends of `window`, on a grid of `shape`.
fn slab_gradient(
    shape: [usize; 3],
    value: &dyn Fn(usize) -> Option<f64>,
    window: Range<usize>,
    slab: usize,
) -> Option<f64> {
    let slab = slab.clamp(1, (window.len() / 2).max(1));
    if window.len() < slab + 1 {
        return None;
    }
    let plane = shape[0] * shape[1];
    let mean = |layers: Range<usize>| {
        let (mut s, mut n) = (0.0, 0usize);
        for c in layers.start * plane..layers.end * plane {
            if let Some(v) = value(c) {
                s += v;
                n += 1;
            }
        }
        (n > 0).then(|| s / n as f64)
    };
    let low = mean(window.start..window.start + slab)?;
    let high = mean(window.end - slab..window.end)?;
    let distance = (window.len() - slab) as f64;
    let g = (high - low) / distance;
    g.is_finite().then_some(g)
}

/// ⟨|u|⟩/⟨u_i⟩ over the fluid cells of the z layers `window` (and of the porous layers along
/// the flow direction); None without net flow there.
pub fn window_hydraulic_tortuosity(field: &FlowField, window: Range<usize>) -> Option<f64> {
    let a = field.direction.index();
    let along = super::hydraulic::porous_layers(field);
    let window = clamp(window, field.shape[2]);
    let [nx, ny, _] = field.shape;
    let (mut mag, mut axial) = (0.0, 0.0);
    for k in window {
        for j in 0..ny {
            for i in 0..nx {
                let c = [i, j, k];
                if !along.contains(&c[a]) || !field.fluid[field.cell_index(i, j, k)] {
                    continue;
                }
                let u = field.cell_velocity(i, j, k);
                mag += (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                axial += u[a];
            }
        }
    }
    (axial > 0.0).then(|| mag / axial)
}

/// Fraction of the window's cells (z layers `window` of a grid of `shape`) that are in `fluid`.
pub fn window_connected_porosity(
    shape: [usize; 3],
    fluid: &[bool],
    window: Range<usize>,
) -> Option<f64> {
    let plane = shape[0] * shape[1];
    let window = clamp(window, shape[2]);
    let cells = fluid.get(window.start * plane..window.end * plane)?;
    (!cells.is_empty()).then(|| cells.iter().filter(|f| **f).count() as f64 / cells.len() as f64)
}

/// The diffusive tortuosity factor inside the z layers `window` of a solved concentration
/// field (`concentration` per cell, x fastest, on a grid of `shape`, 1 at the low end of
/// `axis` and 0 at the high end, unit diffusivity, zero in solid): τ_f = ε_w |∇c|_w / j_w with
/// ε_w the window's pore fraction (`porosity`), j_w the mean flux density through the window
/// and ∇c_w the mean gradient there. Along x or y the gradient is the imposed one (1/N over
/// the N cells, TauFactor's length) and the flux is summed over the window's interior faces;
/// along z the flux is the total one (every plane carries it: `total_flux`, in units of one
/// cell face) and the gradient that of the intrinsic average concentration of `pore` cells
/// between end slabs `slab_layers` thick, as for the permeability.
// The solved field, its grid and the window are separate inputs of one formula.
#[allow(clippy::too_many_arguments)]
pub fn window_diffusive_factor(
    shape: [usize; 3],
    pore: &[bool],
    concentration: &[f64],
    axis: Axis,
    window: Range<usize>,
    slab_layers: usize,
    porosity: f64,
    total_flux: f64,
) -> Option<f64> {
    let window = clamp(window, shape[2]);
    if window.is_empty() || concentration.len() != pore.len() {
        return None;
    }
    let [nx, ny, _] = shape;
    let idx = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    if axis == Axis::Z {
        let value = |c: usize| pore[c].then(|| concentration[c]);
        let slope = -slab_gradient(shape, &value, window, slab_layers)?;
        let j = total_flux / (nx * ny) as f64;
        return (j > 0.0 && slope > 0.0).then(|| porosity * slope / j);
    }
    let a = axis.index();
    let n_a = shape[a];
    if n_a < 2 {
        return None;
    }
    let (mut flux, mut faces) = (0.0, 0usize);
    for k in window.clone() {
        for j in 0..ny {
            for i in 0..nx {
                let c = [i, j, k];
                if c[a] + 1 >= n_a {
                    continue;
                }
                let mut d = c;
                d[a] += 1;
                faces += 1;
                let (p, q) = (idx(c[0], c[1], c[2]), idx(d[0], d[1], d[2]));
                if pore[p] && pore[q] {
                    flux += concentration[p] - concentration[q];
                }
            }
        }
    }
    let j = flux / faces.max(1) as f64;
    let gradient = 1.0 / n_a as f64;
    (j > 0.0).then(|| porosity * gradient / j)
}

fn clamp(window: Range<usize>, n: usize) -> Range<usize> {
    window.start.min(n)..window.end.min(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_box_factor_is_one_in_every_window() {
        // Linear concentration through an open box: τ_f = 1 along z and x.
        let shape = [4, 4, 10];
        let n: usize = shape.iter().product();
        let pore = vec![true; n];
        let cz: Vec<f64> = (0..n)
            .map(|v| 1.0 - ((v / 16) as f64 + 0.5) / 10.0)
            .collect();
        // Total flux: 1/N per face × 16 faces.
        let tz =
            window_diffusive_factor(shape, &pore, &cz, Axis::Z, 3..7, 2, 1.0, 16.0 / 10.0).unwrap();
        assert!((tz - 1.0).abs() < 1e-12, "{tz}");
        let cx: Vec<f64> = (0..n).map(|v| 1.0 - ((v % 4) as f64 + 0.5) / 4.0).collect();
        let tx = window_diffusive_factor(shape, &pore, &cx, Axis::X, 3..7, 2, 1.0, 0.0).unwrap();
        assert!((tx - 1.0).abs() < 1e-12, "{tx}");
    }
}
