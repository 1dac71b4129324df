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
//! - Through the bed (z): the flux is the same on every plane; the gradient is the
//!   least-squares slope of the plane-averaged fluid pressure over the window's layers
//!   (an intrinsic phase average, Whitaker 1986), `K = μ U_s / (−dp/dz)`.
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

/// Bulk permeability (m², superficial) of `field` in the z layers `window` of its grid; None
/// when the window holds no fluid, no flow, or no measurable gradient.
pub fn window_permeability(field: &FlowField, window: Range<usize>) -> Option<f64> {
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
            FlowBoundary::InletOutlet { .. } => -pressure_slope(field, window)?,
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

/// Least-squares slope (Pa/m) of the plane-averaged fluid pressure over the z layers `window`.
fn pressure_slope(field: &FlowField, window: Range<usize>) -> Option<f64> {
    if field.pressure_pa.len() != field.fluid.len() {
        return None;
    }
    let plane = field.shape[0] * field.shape[1];
    let means: Vec<(f64, f64)> = window
        .filter_map(|k| {
            let cells = k * plane..(k + 1) * plane;
            let (mut s, mut n) = (0.0, 0usize);
            for c in cells {
                if field.fluid[c] {
                    s += field.pressure_pa[c];
                    n += 1;
                }
            }
            (n > 0).then(|| (k as f64 * field.voxel_size_m, s / n as f64))
        })
        .collect();
    least_squares_slope(&means)
}

/// Slope of the least-squares line through `points` (x, y); None below two distinct x.
pub fn least_squares_slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx).filter(|s| s.is_finite())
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
/// cell face) and the gradient the least-squares slope of the plane-averaged concentration of
/// `pore` cells over the window.
pub fn window_diffusive_factor(
    shape: [usize; 3],
    pore: &[bool],
    concentration: &[f64],
    axis: Axis,
    window: Range<usize>,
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
        let means: Vec<(f64, f64)> = window
            .filter_map(|k| {
                let (mut s, mut n) = (0.0, 0usize);
                for j in 0..ny {
                    for i in 0..nx {
                        if pore[idx(i, j, k)] {
                            s += concentration[idx(i, j, k)];
                            n += 1;
                        }
                    }
                }
                (n > 0).then(|| (k as f64, s / n as f64))
            })
            .collect();
        let slope = -least_squares_slope(&means)?;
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
    fn slope_of_a_line() {
        let pts: Vec<(f64, f64)> = (0..5).map(|i| (i as f64, 3.0 - 2.0 * i as f64)).collect();
        assert!((least_squares_slope(&pts).unwrap() + 2.0).abs() < 1e-12);
        assert!(least_squares_slope(&pts[..1]).is_none());
    }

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
            window_diffusive_factor(shape, &pore, &cz, Axis::Z, 3..7, 1.0, 16.0 / 10.0).unwrap();
        assert!((tz - 1.0).abs() < 1e-12, "{tz}");
        let cx: Vec<f64> = (0..n).map(|v| 1.0 - ((v % 4) as f64 + 0.5) / 4.0).collect();
        let tx = window_diffusive_factor(shape, &pore, &cx, Axis::X, 3..7, 1.0, 0.0).unwrap();
        assert!((tx - 1.0).abs() < 1e-12, "{tx}");
    }
}
