//! The diffusive tortuosity factor τ_f (TauFactor / PyBaMM sense): `D_eff = D ε / τ_f`.
//!
//! Steady diffusion ∇²c = 0 in the pore phase, cell-centred finite volumes on the voxels:
//!
//! - **Ends (TauFactor convention):** c = 1 and c = 0 are fixed on the planes just outside the
//!   image — the two faces of the image normal to the direction — so the first and last voxel
//!   centres lie h/2 from them and the transport length is L = N h (not (N − 1) h as in PuMA or
//!   PoreSpy, which fix the first and last voxel layers).
//! - **Sides:** [`SideWalls::NoFlux`] by default (TauFactor's default, right for any image), or
//!   [`SideWalls::Periodic`] for periodic images. For mirror-symmetric cells (SC arrays) both
//!   give the same τ_f; for random packings they differ by ~1 %.
//! - **Solid:** no flux (zero-flux voxel faces). Fluid not connected to either end is left out
//!   (it carries no flux and would make the system singular); dead ends connected to one end stay.
//!
//! [`effective_diffusivity`] is the same solve for a multi-phase image (a diffusivity per voxel,
//! harmonic-mean face conductances), used to check the solver on layered media.
//!
//! Then `τ_f = ε A ΔC / (J L)` with J the total flux (the mean of inlet and outlet fluxes), A the
//! full cross-section, ε the fluid fraction of the whole image (all cells the input marks fluid),
//! and [`effective_transport`] ε/τ (seed eq. 23–24). A straight open channel gives τ_f = 1.
//! The conductances of a multi-phase image are stored as `f32` (relative rounding 6e-8, far
//! below the solver tolerance); binary images use exact integer weights.
//!
//! Solver: conjugate gradients preconditioned by one W-cycle of the aggregation multigrid of
//! [`super::multigrid`] — the iteration count hardly grows with N — in `f64`, deterministic for
//! any thread count. Stop: relative residual and relative change of τ_f between checks both below
//! [`DiffusionParams::tolerance`]; otherwise `converged = false` (data, not an error).

use super::linalg::{self, Control};
use super::multigrid::Multigrid;
use super::operators::{grid_neighbour, Stencil};
use super::params::{DiffusionInfo, DiffusionParams, SideWalls};
use crate::model::{Axis, VoxelGrid};
use crate::{Error, Result};
use rayon::prelude::*;
use std::cell::RefCell;
use std::time::Instant;

/// Effective transport ratio ε/τ (seed eq. 23–24: D_eff = D ε/τ, κ_eff = κ ε/τ), for either the
/// diffusive tortuosity factor or the streamline tortuosity — say which when reporting it.
pub fn effective_transport(porosity: f64, tortuosity: f64) -> f64 {
    porosity / tortuosity
}

/// τ_f with default settings, in the shape the transport workflow takes:
/// `(τ_f, iterations, converged)`.
pub fn tortuosity_factor_default(
    grid: &VoxelGrid,
    fluid: &[bool],
    axis: Axis,
) -> Result<(f64, usize, bool)> {
    let info = tortuosity_factor(grid, fluid, axis, &DiffusionParams::default())?;
    Ok((info.tau_factor, info.iterations, info.converged))
}

/// Cells reachable through fluid from the low or the high end plane along `axis`.
///
/// A flood fill from every fluid cell of the two end planes; the set reached does not
/// depend on the visiting order, so a stack of linear indices serves.
fn connected_to_ends(
    shape: [usize; 3],
    fluid: &[bool],
    axis: usize,
    periodic: [bool; 3],
) -> Vec<bool> {
    let idx = |c: [usize; 3]| c[0] + shape[0] * (c[1] + shape[1] * c[2]);
    let mut seen = vec![false; fluid.len()];
    let mut stack: Vec<usize> = Vec::new();
    let (b1, b2) = ((axis + 1) % 3, (axis + 2) % 3);
    for end in [0, shape[axis] - 1] {
        for u in 0..shape[b1] {
            for v in 0..shape[b2] {
                let mut c = [0; 3];
                (c[axis], c[b1], c[b2]) = (end, u, v);
                let ci = idx(c);
                if fluid[ci] && !seen[ci] {
                    seen[ci] = true;
                    stack.push(ci);
                }
            }
        }
    }
    let plane = shape[0] * shape[1];
    while let Some(ci) = stack.pop() {
        let c = [ci % shape[0], (ci / shape[0]) % shape[1], ci / plane];
        for b in 0..3 {
            for up in [true, false] {
                let Some(q) = grid_neighbour(shape, periodic, c, b, up) else {
                    continue;
                };
                let qi = idx(q);
                if fluid[qi] && !seen[qi] {
                    seen[qi] = true;
                    stack.push(qi);
                }
            }
        }
    }
    seen
}

/// The diffusive tortuosity factor of the `fluid` cells of `grid` along `axis` (see module doc).
pub fn tortuosity_factor(
    grid: &VoxelGrid,
    fluid: &[bool],
    axis: Axis,
    params: &DiffusionParams,
) -> Result<DiffusionInfo> {
    let d: Vec<f64> = fluid.iter().map(|&f| if f { 1.0 } else { 0.0 }).collect();
    if fluid.len() != grid.shape.iter().product::<usize>() {
        return Err(Error::Usage(format!(
            "tortuosity factor: fluid mask has {} cells, grid shape {:?} has {}",
            fluid.len(),
            grid.shape,
            grid.shape.iter().product::<usize>()
        )));
    }
    let solved = effective_diffusivity(grid, &d, axis, params).map(|(_, info)| info);
    super::memory::return_freed_memory();
    solved
}

/// Effective diffusivity of a multi-phase image along `axis`: `diffusivity` per cell (x fastest,
/// 0 = impermeable), face conductances the harmonic mean of the two cells, the same end and
/// side conditions as [`tortuosity_factor`]. Returns `(D_eff, info)` where `D_eff` is in the
/// units of `diffusivity` and, in `info`, ε is the fraction of cells with D > 0 and
/// τ_f = ε D_max / D_eff (D_max the largest diffusivity) — the binary definition when the
/// image has one conducting phase.
pub fn effective_diffusivity(
    grid: &VoxelGrid,
    diffusivity: &[f64],
    axis: Axis,
    params: &DiffusionParams,
) -> Result<(f64, DiffusionInfo)> {
    let t0 = Instant::now();
    let shape = grid.shape;
    let total: usize = shape.iter().product();
    if shape.contains(&0) || diffusivity.len() != total {
        return Err(Error::Usage(format!(
            "effective diffusivity: {} values for grid shape {:?} ({total} cells)",
            diffusivity.len(),
            shape
        )));
    }
    if diffusivity.iter().any(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(Error::Usage(
            "effective diffusivity: diffusivities must be finite and >= 0".into(),
        ));
    }
    let d_max = diffusivity.iter().cloned().fold(0.0, f64::max);
    let fluid: Vec<bool> = diffusivity.iter().map(|&d| d > 0.0).collect();
    let fluid = &fluid[..];
    // Scale to D_max = 1 so the stored weights are O(1).
    let kd: Vec<f64> = diffusivity
        .iter()
        .map(|&d| if d_max > 0.0 { d / d_max } else { 0.0 })
        .collect();
    let harmonic = |p: f64, q: f64| {
        if p + q > 0.0 {
            2.0 * p * q / (p + q)
        } else {
            0.0
        }
    };
    let a = axis.index();
    let side = params.side_walls == SideWalls::Periodic;
    let mut periodic = [side; 3];
    periodic[a] = false;
    let active = connected_to_ends(shape, fluid, a, periodic);
    let porosity = fluid.iter().filter(|f| **f).count() as f64 / total as f64;

    let mut op = Stencil::identity(shape, periodic);
    op.active.copy_from_slice(&active);
    // One z-plane per task; each cell's sums run in the same order as a serial loop would.
    let mut rhs = vec![0.0; total];
    let plane = shape[0] * shape[1];
    let [w0, w1, w2] = &mut op.w;
    op.diag
        .par_chunks_mut(plane)
        .zip(w0.par_chunks_mut(plane))
        .zip(w1.par_chunks_mut(plane))
        .zip(w2.par_chunks_mut(plane))
        .zip(rhs.par_chunks_mut(plane))
        .enumerate()
        .for_each(|(k, ((((diag_k, w0_k), w1_k), w2_k), rhs_k))| {
            let mut w_k = [w0_k, w1_k, w2_k];
            for j in 0..shape[1] {
                for i in 0..shape[0] {
                    let c = [i, j, k];
                    let local = i + shape[0] * j;
                    let ci = local + plane * k;
                    if !active[ci] {
                        continue;
                    }
                    let mut diag = 0.0f64;
                    for (b, w_b) in w_k.iter_mut().enumerate() {
                        for up in [true, false] {
                            match grid_neighbour(shape, periodic, c, b, up) {
                                // Beyond an end plane: fixed concentration at h/2.
                                None if b == a => {
                                    diag += 2.0 * kd[ci];
                                    if !up {
                                        rhs_k[local] += 2.0 * kd[ci];
                                    }
                                }
                                None => {}
                                Some(q) => {
                                    let qi = q[0] + shape[0] * (q[1] + shape[1] * q[2]);
                                    if qi != ci && active[qi] {
                                        let wv = harmonic(kd[ci], kd[qi]);
                                        diag += wv;
                                        if up {
                                            w_b[local] = wv as f32;
                                        }
                                    }
                                }
                            }
                        }
                    }
                    diag_k[local] = diag as f32;
                }
            }
        });
    let n_a = shape[a];
    let section = (total / n_a) as f64;
    // The active cells of one end layer, in increasing index order (the flux sums below
    // add them in that order).
    let layer_cells = |layer: usize| -> Vec<usize> {
        let stride = [1, shape[0], plane][a];
        let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
        let stride_of = |b: usize| [1, shape[0], plane][b];
        let mut v: Vec<usize> = (0..shape[b1])
            .flat_map(|u| (0..shape[b2]).map(move |w| u * stride_of(b1) + w * stride_of(b2)))
            .map(|c| c + layer * stride)
            .filter(|&c| active[c])
            .collect();
        v.sort_unstable();
        v
    };
    let inlet = layer_cells(0);
    let outlet = layer_cells(n_a - 1);
    let tau_of = |c: &[f64]| -> f64 {
        let j_in: f64 = inlet.iter().map(|&i| 2.0 * kd[i] * (1.0 - c[i])).sum();
        let j_out: f64 = outlet.iter().map(|&i| 2.0 * kd[i] * c[i]).sum();
        let j = 0.5 * (j_in + j_out);
        if j > 0.0 {
            porosity * section / (j * n_a as f64)
        } else {
            f64::INFINITY
        }
    };

    let mut c = vec![0.0; total];
    if inlet.is_empty() || outlet.is_empty() {
        // Nothing percolates (no fluid on one of the end planes, or none at all).
        let info = DiffusionInfo {
            tau_factor: f64::INFINITY,
            porosity,
            effective_porosity: 0.0,
            iterations: 0,
            converged: true,
            residual: 0.0,
            wall_s: t0.elapsed().as_secs_f64(),
            concentration: c,
        };
        return Ok((0.0, info));
    }
    // Unit couplings between neighbouring pore cells: derived from the mask instead of stored
    // when they all are (the same products bit for bit, 12 bytes less per cell).
    op.use_unit_weights();
    let mg = Multigrid::new(op, &params.multigrid);
    let op = mg.fine();
    let mut last = f64::NAN;
    let mut converged = false;
    let mut cancelled = false;
    let check = params.check_every.max(1);
    // One set of cycle buffers for every CG iteration (fresh ones would cost page faults).
    let scratch = RefCell::new(super::multigrid::CycleScratch::default());
    let info = linalg::pcg(
        |x, y| op.apply(x, y),
        |r, z| mg.precondition_with(r, z, &mut scratch.borrow_mut()),
        &rhs,
        &mut c,
        params.max_iterations,
        |it, x, rel| {
            if super::cancel::requested() {
                cancelled = true;
                return Control::Stop;
            }
            if it % check != 0 && rel >= params.tolerance {
                return Control::Continue;
            }
            let tau = tau_of(x);
            let change = ((tau - last) / tau).abs();
            last = tau;
            if rel < params.tolerance && change < params.tolerance && !change.is_nan() {
                converged = true;
                Control::Stop
            } else {
                Control::Continue
            }
        },
    );
    if cancelled {
        return Err(Error::Interrupted);
    }
    let mut r = vec![0.0; total];
    op.residual(&c, &rhs, &mut r);
    let residual = linalg::norm(&r) / linalg::norm(&rhs);
    let tau = tau_of(&c);
    let d_eff = if tau.is_finite() {
        porosity / tau * d_max
    } else {
        0.0
    };
    let info = DiffusionInfo {
        tau_factor: tau,
        porosity,
        effective_porosity: if tau.is_finite() {
            effective_transport(porosity, tau)
        } else {
            0.0
        },
        iterations: info.iterations,
        converged,
        residual,
        wall_s: t0.elapsed().as_secs_f64(),
        concentration: c,
    };
    Ok((d_eff, info))
}
