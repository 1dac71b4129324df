//! The native voxel Stokes solver: [`NativeStokes`] (implements [`FlowSolver`], name "native").
//!
//! Creeping flow μ∇²u = ∇p − f, ∇·u = 0 (seed eq. 17–18 without inertia; the body force f is
//! the seed's momentum source of eq. 22) on the pore voxels, discretised on the staggered
//! (MAC) grid: face-normal velocities on voxel faces, pressure in voxels. A face is open when
//! both of its voxels are fluid; closed faces carry zero velocity (no-slip, no penetration).
//! Tangential no-slip walls sit on the voxel boundary, half a spacing from the face centre:
//! a neighbour face whose two voxels are both solid adds 2 to the diagonal (ghost value −u),
//! an edge neighbour (one voxel solid) adds [`StokesParams::edge_wall_coefficient`].
//! Optionally ([`NativeStokes::with_surfaces`], case key `[flow] subvoxel`) the walls sit at
//! the analytic particle and plate surfaces instead: each closed stencil arm whose segment
//! crosses a surface at a fraction θ of the spacing adds 1/θ (Shortley–Weller, see
//! [`super::subvoxel`]); the voxel mask (open faces, pressure cells) is unchanged.
//!
//! # Method, and why
//!
//! The discrete system is the symmetric saddle-point problem
//! `[A G; Gᵀ 0] [u; p] = [f; h]` (A the MAC vector Laplacian, G the pressure gradient).
//! It is solved by preconditioned MINRES with the block-diagonal preconditioner
//! `diag(M_A⁻¹, M_S⁻¹)`: `M_A⁻¹` is one W-cycle of a geometric-aggregation multigrid per
//! velocity component (A is block-diagonal by component, see [`super::multigrid`]; Jacobi
//! smoothing with Chebyshev damping factors, [`super::MultigridParams::chebyshev_fraction`]) and
//! `M_S⁻¹` approximates the inverse Schur complement (GᵀA⁻¹G)⁻¹, chosen by
//! [`StokesParams::pressure`]: the identity (exact in open periodic space, right for dilute
//! arrays) or BFBt ([`super::schur`], for tortuous pores, where S behaves like a Darcy
//! operator at low frequencies); `Auto` picks by the domain size in hydraulic radii.
//! Compared with the alternatives on 2 cores:
//!
//! - a SIMPLE/PISO or artificial-compressibility iteration (what simpleFoam does) needs
//!   thousands of sweeps whose count grows with N², and lattice Boltzmann needs ~N²/ν time
//!   steps of 19 populations per voxel;
//! - Uzawa with inner solves nests two iterations;
//! - MINRES with a multigrid block preconditioner needs a nearly N-independent number of
//!   iterations (each ≈ one W-cycle per component, two pressure-Poisson cycles with BFBt,
//!   plus one operator product), keeps six work vectors besides the solution (see
//!   [`linalg::minres`]), and is matrix-free: the operators are 7-point stencils with `f32`
//!   integer weights; MINRES and the operator products are `f64`, the multigrid cycles of
//!   the preconditioner run on `f32` work vectors (half the memory traffic of the dominant
//!   part; the coarsest solve is `f64`) unless [`super::MultigridParams::f32_work`] is off;
//!   the right-hand side (small integers) is stored as `f32`.
//!
//! Memory: the MINRES vectors hold only the unknowns that can be non-zero — the open faces
//! and the fluid cells ([`super::compact`], ≈ 48 % of all faces and cells for a 50 %-porous
//! sphere packing); each operator product scatters them into full-grid scratch buffers, runs
//! the structured kernels and gathers the result, and each multigrid cycle of the
//! preconditioner scatters them straight into its own `f32` work vector and gathers from it
//! (no full-grid `f64` copy in between: 8–12 % less CPU time at 128³). The left-out
//! rows are identities with a zero right-hand side whose solution is exactly zero, so the
//! iteration is the same; only the order of the reductions' partial sums changes (k agreed
//! to 6e-16 relative at 128³). The fine velocity operators store no couplings (all 1 between
//! open faces, derived from the mask: [`Stencil::use_unit_weights`]).
//!
//! Every kernel is rayon-parallel over z-planes and every reduction sums fixed 4096-element
//! chunks in order, so results are bit-identical for any thread count.
//!
//! Creeping flow is linear: the solve uses lattice units (h = μ = 1, unit body force or unit
//! inlet velocity) and the field is scaled afterwards so that the Reynolds number
//! `Re = ρ U L / μ` equals [`FlowRequest::reynolds`], with L the sample length along the flow
//! direction and U, as in the OpenFOAM engine, the mean velocity over the fluid cells
//! (periodic; OpenFOAM's `meanVelocityForce` Ubar) or the inlet velocity (inlet-outlet).
//!
//! An engine made with [`NativeStokes::keeping_system`] keeps each periodic system after its
//! solve: a periodic system depends on the flow direction only through its right-hand side,
//! so the next direction of the same fluid mask reuses the operators, the hierarchies and
//! BFBt (`calsim transport` over several axes: one setup instead of three, the same results
//! bit for bit).
//!
//! # Boundary conditions
//!
//! - `Periodic`: all axes periodic, mean body force along the flow direction; the reported
//!   `pressure_pa` is the periodic part (the total pressure is `p − G·x`), and
//!   `FlowBoundary::Periodic::pressure_gradient_pa_m` is the applied G.
//! - `InletOutlet`: `reservoir_voxels` open layers are added at both ends of the flow
//!   direction; uniform normal inlet velocity with zero tangential velocity at the low end,
//!   p = 0 and zero-gradient velocity at the high end, lateral sides periodic. The pressure
//!   drop is measured between the mean pressures of the two reservoir layers touching the
//!   sample (`measured_length_m` = (N + 1) h between their centres).
//!
//! # Stop criterion
//!
//! At the first iteration where both hold: the relative change of the permeability estimate
//! over the last [`StokesParams::check_every`] iterations is below [`StokesParams::tolerance`],
//! AND the true relative residual ‖b − K x‖/‖b‖ of the whole saddle-point system is below the
//! same tolerance. Both are looked at only near convergence, where MINRES' cheap
//! preconditioned-norm estimate is within 100× of the tolerance. The true residual costs one
//! operator product, so it is evaluated only where it is predicted to pass: where the estimate
//! times the ratio true / estimate of the last evaluation is below 1.25 × the tolerance (the
//! first evaluation once the estimate is within 10× of it). Not converging within
//! [`StokesParams::max_iterations`] is reported as `converged = false`.

use super::compact::Packed;
use super::linalg::{self, Control};
use super::multigrid::{CycleInput, CycleOutput, CycleScratch, Multigrid};
use super::operators::{RowScratch, Stencil};
use super::params::{PressurePreconditioner, StokesParams};
use super::schur::{self, Bfbt, BfbtWork};
use super::simd::with_avx2;
use super::subvoxel::{Crossing, SegmentFrame, SolidSurfaces, SubvoxelInfo};
use crate::model::{
    BoundaryKind, FlowBoundary, FlowField, FlowRequest, FlowSolveInfo, FlowSolver, VoxelGrid,
};
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The native voxel Stokes engine.
#[derive(Debug, Default)]
pub struct NativeStokes {
    params: StokesParams,
    /// Analytic solid surfaces for sub-voxel walls ([`super::subvoxel`]); `None`: staircase.
    surfaces: Option<Arc<SolidSurfaces>>,
    /// Keep the last periodic system for the next request ([`NativeStokes::keeping_system`]).
    keep_system: bool,
    /// The kept system; `None` until a periodic solve with `keep_system` ran.
    kept: Mutex<Option<KeptSystem>>,
}

impl Clone for NativeStokes {
    /// The same settings; the clone keeps no system yet.
    fn clone(&self) -> Self {
        NativeStokes {
            params: self.params.clone(),
            surfaces: self.surfaces.clone(),
            keep_system: self.keep_system,
            kept: Mutex::new(None),
        }
    }
}

/// A periodic system with what it was built from. A periodic system depends on the flow
/// direction only through its right-hand side (the unit body force on the open faces of the
/// flow component), so the next direction of the same pore space reuses the operators, the
/// multigrid hierarchies and BFBt, and only rewrites that.
struct KeptSystem {
    /// The request's fluid mask the system was built from (on `sys.n`, which is the image
    /// grid: a periodic system has no reservoir layers).
    fluid: Vec<bool>,
    sys: System,
    subvoxel: Option<SubvoxelInfo>,
}

impl std::fmt::Debug for KeptSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KeptSystem")
            .field("shape", &self.sys.n)
            .field("unknowns", &self.sys.coff[4])
            .finish_non_exhaustive()
    }
}

impl NativeStokes {
    /// An engine with the given settings (staircase walls).
    pub fn new(params: StokesParams) -> Self {
        NativeStokes {
            params,
            surfaces: None,
            keep_system: false,
            kept: Mutex::new(None),
        }
    }

    /// The same engine keeping each periodic system after its solve, so that a following
    /// periodic request on the same fluid mask (another direction of the same image) skips
    /// the setup: the same results bit for bit, one setup instead of three for x, y and z. The
    /// kept system holds its memory (about half of a solve's peak) until the next request
    /// that cannot use it, or until the engine is dropped.
    pub fn keeping_system(mut self) -> Self {
        self.keep_system = true;
        self
    }

    /// The same engine with sub-voxel no-slip walls from `surfaces` ([`super::subvoxel`]),
    /// which must belong to the grid of every request it then solves (same shape).
    pub fn with_surfaces(mut self, surfaces: SolidSurfaces) -> Self {
        self.surfaces = Some(Arc::new(surfaces));
        self
    }

    /// The analytic surfaces, when sub-voxel walls are on.
    pub fn surfaces(&self) -> Option<&SolidSurfaces> {
        self.surfaces.as_deref()
    }

    /// Its settings.
    pub fn params(&self) -> &StokesParams {
        &self.params
    }
}

impl FlowSolver for NativeStokes {
    fn name(&self) -> &'static str {
        "native"
    }

    fn solve(&self, request: &FlowRequest<'_>) -> Result<(FlowField, FlowSolveInfo)> {
        let threads = request.threads.max(1);
        // Only an engine keeping its system serialises its solves on the lock.
        let mut unkept = None;
        let mut guard = self
            .keep_system
            .then(|| self.kept.lock().unwrap_or_else(|e| e.into_inner()));
        let kept: &mut Option<KeptSystem> = match guard.as_mut() {
            Some(g) => g,
            None => &mut unkept,
        };
        let solve = |kept: &mut Option<KeptSystem>| {
            solve_stokes(
                request,
                &self.params,
                self.surfaces(),
                self.keep_system,
                kept,
            )
        };
        let solved = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(move || solve(kept)),
            Err(_) => solve(kept),
        };
        drop(guard);
        // The system and its hierarchies are gone unless kept: give their freed pages back
        // before the next solve (see `super::memory`).
        super::memory::return_freed_memory();
        solved
    }
}

/// Darcy permeability (m², superficial) of a field this solver produced:
/// `K = μ U_s / G` (periodic) or `K = μ U_s L / Δp` (inlet-outlet).
pub fn darcy_permeability(field: &FlowField) -> f64 {
    let us = field.superficial_velocity_m_s();
    match field.boundary {
        FlowBoundary::Periodic {
            pressure_gradient_pa_m,
        } => field.viscosity_pa_s * us / pressure_gradient_pa_m,
        FlowBoundary::InletOutlet {
            pressure_drop_pa,
            measured_length_m,
            ..
        } => field.viscosity_pa_s * us * measured_length_m / pressure_drop_pa,
    }
}

/// The discrete problem in lattice units.
struct System {
    /// Cells (including reservoirs).
    n: [usize; 3],
    periodic: [bool; 3],
    fluid: Vec<bool>,
    /// Face-grid shape of each velocity component.
    comp_shape: [[usize; 3]; 3],
    /// Offsets of u0, u1, u2, p in the flat saddle-point vector; `offset[4]` is its length.
    offset: [usize; 5],
    mg: Vec<Multigrid>,
    /// Right-hand side; its entries are small integers (0, ±1, 2), exact in `f32`, which
    /// halves its memory. Over the full grid (`offset`) while the system is assembled, compact
    /// (`coff`) after [`System::pack`].
    rhs: Vec<f32>,
    /// Inverse of the pressure-block preconditioner per cell (see [`schur_diagonal`]);
    /// empty when [`System::bfbt`] is used instead. Compact after [`System::pack`].
    p_scale: Vec<f64>,
    /// The BFBt pressure preconditioner ([`PressurePreconditioner::Bfbt`]).
    bfbt: Option<Bfbt>,
    /// The unknowns actually stored ([`super::compact`]): the active faces of each velocity
    /// component and the fluid cells. Every other entry of the saddle-point system is an
    /// identity row with a zero right-hand side, i.e. identically zero, so MINRES works on
    /// the compact vector (offsets `coff`) and the kernels on full scratch buffers.
    packed: Vec<Packed>,
    /// Offsets of u0, u1, u2, p in the compact vector; `coff[4]` is its length.
    coff: [usize; 5],
    /// Full-grid buffers the compact vectors are scattered into around each kernel.
    scratch: Mutex<Scratch>,
}

/// Scratch of [`System::apply`] and [`System::precondition`], reused every iteration: two
/// velocity-component-sized buffers (a component's input to the operator product, whose
/// output goes straight to the compact vector; in the preconditioner the two cell vectors of
/// BFBt) and one cell-sized one (the pressure).
#[derive(Debug, Default)]
struct Scratch {
    a: Vec<f64>,
    b: Vec<f64>,
    p: Vec<f64>,
    /// The multigrid cycles' work buffers, shared by the four hierarchies.
    mg: CycleScratch,
}

fn cell_index(n: [usize; 3], c: [usize; 3]) -> usize {
    c[0] + n[0] * (c[1] + n[1] * c[2])
}

impl System {
    fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// The two cells of face `f` of component `a` (low, high); `None` outside the domain.
    fn face_cells(&self, a: usize, f: [usize; 3]) -> (Option<[usize; 3]>, Option<[usize; 3]>) {
        let hi = (f[a] < self.n[a]).then_some(f);
        let lo = if f[a] > 0 {
            let mut q = f;
            q[a] -= 1;
            Some(q)
        } else if self.periodic[a] {
            let mut q = f;
            q[a] = self.n[a] - 1;
            Some(q)
        } else {
            None
        };
        (lo, hi)
    }

    fn is_fluid(&self, c: Option<[usize; 3]>) -> bool {
        // Outside the domain counts as fluid (only the open ends of the flow axis are outside).
        c.is_none_or(|c| self.fluid[cell_index(self.n, c)])
    }

    /// y = K x for the saddle-point operator, on compact vectors (see [`System::packed`]).
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let o = self.coff;
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let Scratch { a: xa, p: pf, .. } = &mut *guard;
        self.packed[3].scatter(&x[o[3]..o[4]], pf);
        let (yu, yp) = y.split_at_mut(o[3]);
        yp.iter_mut().for_each(|v| *v = 0.0);
        let mut rest = yu;
        for a in 0..3 {
            let (yc, r) = rest.split_at_mut(o[a + 1] - o[a]);
            rest = r;
            let op = self.mg[a].fine();
            let len = op.len();
            self.packed[a].scatter(&x[o[a]..o[a + 1]], xa);
            self.momentum_packed(a, op, &xa[..len], pf, yc);
            self.add_divergence(a, &xa[..len], yp);
        }
    }

    /// `yc = A_a x_a + G_a p` on the open faces of component `a`, written straight into the
    /// compact output `yc` (one pass: each row's stencil product, its pressure gradient and
    /// its compaction; the same values bit for bit as the product, then the gradient added,
    /// then a gather).
    fn momentum_packed(&self, a: usize, op: &Stencil, xa: &[f64], p: &[f64], yc: &mut [f64]) {
        let s = self.comp_shape[a];
        self.packed[a].par_planes_mut(yc, |k, out| {
            with_avx2(
                #[inline(always)]
                || {
                    let mut rs = RowScratch::new(s[0]);
                    let (mut row, mut dp) = (vec![0.0; s[0]], vec![0.0; s[0]]);
                    let mut m = 0;
                    for j in 0..s[1] {
                        op.apply_row(xa, j, k, &mut rs, &mut row);
                        schur::pressure_difference_row(self.n, s, a, [j, k], p, &mut dp);
                        let act = &op.active[s[0] * (j + s[1] * k)..s[0] * (j + s[1] * k + 1)];
                        for i in 0..s[0] {
                            if act[i] {
                                out[m] = row[i] + dp[i];
                                m += 1;
                            }
                        }
                    }
                    debug_assert_eq!(m, out.len(), "the compact plane holds its open faces");
                },
            )
        });
    }

    /// yp += Gᵀ_a u_a (= −∂u_a/∂x_a) on the fluid cells (compact `yp`, full `ua`); summed
    /// over the components in order, exactly the MAC divergence of the whole field. Row by
    /// row: cell (i, j, k) reads faces i and i + 1 of its face row along x, or the same i of
    /// face rows j, j + 1 (k, k + 1) along y (z); the upper face wraps to 0 on a periodic
    /// axis (an open axis has n + 1 faces).
    fn add_divergence(&self, a: usize, ua: &[f64], yp: &mut [f64]) {
        let n = self.n;
        let cs = self.comp_shape[a];
        let face_row = |j: usize, k: usize| cs[0] * (j + cs[1] * k);
        self.packed[3].par_rows_mut(yp, |j, k, offsets, values| {
            let base = n[0] * j;
            let lo_row = face_row(j, k);
            // Index step between neighbouring faces along a, and the last face position.
            let (step, last) = [
                (1, cs[0] - 1),
                (cs[0], cs[1] - 1),
                (cs[0] * cs[1], cs[2] - 1),
            ][a];
            let row_pos = [0, j, k][a];
            for (v, &l) in values.iter_mut().zip(offsets) {
                let i = l as usize - base;
                let lo = lo_row + i;
                let pos = if a == 0 { i } else { row_pos };
                // The upper face: one step up, or back to face 0 across a periodic end.
                let hi = if pos == last {
                    lo - last * step
                } else {
                    lo + step
                };
                *v += ua[lo] - ua[hi];
            }
        });
    }

    /// z = M⁻¹ r, the block-diagonal preconditioner, on compact vectors (scattered straight
    /// into the cycles' work vectors, see [`Multigrid::precondition_between`]).
    fn precondition(&self, r: &[f64], z: &mut [f64]) {
        let o = self.coff;
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let Scratch {
            a: full_a,
            b: full_b,
            mg: cs,
            ..
        } = &mut *guard;
        let (zu, zp) = z.split_at_mut(o[3]);
        let mut rest = zu;
        for a in 0..3 {
            let (za, tail) = rest.split_at_mut(o[a + 1] - o[a]);
            rest = tail;
            self.mg[a].precondition_between(
                CycleInput::Packed(&self.packed[a], &r[o[a]..o[a + 1]]),
                CycleOutput::Packed(&self.packed[a], za),
                cs,
            );
        }
        if let Some(b) = &self.bfbt {
            let work = BfbtWork {
                q: full_a,
                middle: full_b,
                cycle: cs,
            };
            b.apply_packed(self.velocity_ops(), &self.packed[3], &r[o[3]..], zp, work);
            return;
        }
        zp.par_iter_mut()
            .zip(r[o[3]..].par_iter().zip(self.p_scale.par_iter()))
            .for_each(|(zi, (ri, si))| *zi = ri * si);
    }

    /// Switch to compact storage once the system is assembled: index the unknowns, compact
    /// the right-hand side and the pressure scaling, allocate the scratch buffers.
    fn pack(&mut self) {
        let cells = self.cells();
        let mut packed: Vec<Packed> = (0..3)
            .map(|a| {
                let op = self.mg[a].fine();
                Packed::new(op.shape, |i| op.active[i])
            })
            .collect();
        packed.push(Packed::new(self.n, |i| self.fluid[i]));
        let mut coff = [0usize; 5];
        for b in 0..4 {
            coff[b + 1] = coff[b] + packed[b].len();
        }
        let mut rhs = vec![0.0f32; coff[4]];
        for b in 0..4 {
            let full = &self.rhs[self.offset[b]..self.offset[b + 1]];
            let part = &mut rhs[coff[b]..coff[b + 1]];
            packed[b].for_each(|m, i| part[m] = full[i]);
        }
        self.rhs = rhs;
        if !self.p_scale.is_empty() {
            let mut ps = vec![0.0; packed[3].len()];
            packed[3].gather(&self.p_scale, &mut ps);
            self.p_scale = ps;
        }
        let comp = (0..3)
            .map(|a| packed[a].full_len())
            .max()
            .unwrap_or(0)
            .max(cells);
        self.scratch = Mutex::new(Scratch {
            a: vec![0.0; comp],
            b: vec![0.0; comp],
            p: vec![0.0; cells],
            mg: CycleScratch::default(),
        });
        self.packed = packed;
        self.coff = coff;
    }

    /// Make a packed periodic system drive the flow along `flow`: the right-hand side that
    /// [`build_system`] gives a periodic system, a unit body force on every open face of the
    /// flow component and zero elsewhere (compact layout).
    fn drive_periodic(&mut self, flow: usize) {
        for b in 0..4 {
            let v = if b == flow { 1.0 } else { 0.0 };
            self.rhs[self.coff[b]..self.coff[b + 1]].fill(v);
        }
    }

    /// The full-grid saddle-point vector (layout `offset`) of a compact one.
    fn expand(&self, x: &[f64]) -> Vec<f64> {
        let mut full = vec![0.0; self.offset[4]];
        for b in 0..4 {
            self.packed[b].scatter(
                &x[self.coff[b]..self.coff[b + 1]],
                &mut full[self.offset[b]..self.offset[b + 1]],
            );
        }
        full
    }

    fn velocity_ops(&self) -> [&Stencil; 3] {
        [self.mg[0].fine(), self.mg[1].fine(), self.mg[2].fine()]
    }
}

/// Indices, in velocity component `a`, of the lower and upper faces of cell `c`
/// along `a` (the upper one wraps to 0 across a periodic end).
fn cell_faces(sys: &System, c: [usize; 3], a: usize) -> [usize; 2] {
    let cs = sys.comp_shape[a];
    let mut h = c;
    h[a] += 1;
    if h[a] == cs[a] {
        h[a] = 0;
    }
    [c, h].map(|f| f[0] + cs[0] * (f[1] + cs[1] * f[2]))
}

/// Diagonal estimate of the Schur complement GᵀA⁻¹G per fluid cell: Σ over its open faces of
/// 1/A_ff. In open space it is 1 (the MAC Schur complement is the identity there); in a
/// channel one voxel wide it drops to ~0.2, where the identity would over-weight the pressure.
/// Returns its inverse (1 for solid cells and cells without open faces).
fn schur_diagonal(sys: &System) -> Vec<f64> {
    let mut out = vec![1.0; sys.cells()];
    for (c, ci) in fluid_cells(sys) {
        let mut s = 0.0;
        for a in 0..3 {
            let op = sys.mg[a].fine();
            for fi in cell_faces(sys, c, a) {
                if op.active[fi] {
                    s += 1.0 / op.diag[fi] as f64;
                }
            }
        }
        if s > 0.0 {
            out[ci] = 1.0 / s;
        }
    }
    out
}

/// The fluid cells of `sys` as (coordinates, index), in index order (x fastest).
fn fluid_cells(sys: &System) -> impl Iterator<Item = ([usize; 3], usize)> + '_ {
    let n = sys.n;
    (0..sys.cells())
        .filter(|&ci| sys.fluid[ci])
        .map(move |ci| ([ci % n[0], (ci / n[0]) % n[1], ci / (n[0] * n[1])], ci))
}

/// Build the lattice-unit system: extended fluid mask, operators, right-hand side.
fn build_system(
    fluid_in: &[bool],
    shape: [usize; 3],
    flow: usize,
    boundary: BoundaryKind,
    reservoir: usize,
    params: &StokesParams,
    surfaces: Option<&SolidSurfaces>,
) -> (System, Option<SubvoxelInfo>) {
    let mut n = shape;
    let mut periodic = [true; 3];
    let fluid: Vec<bool> = match boundary {
        BoundaryKind::Periodic => fluid_in.to_vec(),
        BoundaryKind::InletOutlet => {
            n[flow] += 2 * reservoir;
            periodic[flow] = false;
            let mut f = vec![true; n[0] * n[1] * n[2]];
            for k in 0..shape[2] {
                for j in 0..shape[1] {
                    for i in 0..shape[0] {
                        let mut c = [i, j, k];
                        let src = cell_index(shape, c);
                        c[flow] += reservoir;
                        f[cell_index(n, c)] = fluid_in[src];
                    }
                }
            }
            f
        }
    };
    let mut comp_shape = [n; 3];
    for (a, cs) in comp_shape.iter_mut().enumerate() {
        if !periodic[a] {
            cs[a] += 1;
        }
    }
    let mut offset = [0usize; 5];
    for a in 0..3 {
        offset[a + 1] = offset[a] + comp_shape[a].iter().product::<usize>();
    }
    offset[4] = offset[3] + n.iter().product::<usize>();
    let mut sys = System {
        n,
        periodic,
        fluid,
        comp_shape,
        offset,
        mg: Vec::new(),
        rhs: vec![0.0f32; offset[4]],
        p_scale: Vec::new(),
        bfbt: None,
        packed: Vec::new(),
        coff: [0; 5],
        scratch: Mutex::new(Scratch::default()),
    };

    let frame = SegmentFrame {
        periodic,
        open_axis: (boundary == BoundaryKind::InletOutlet).then_some((flow, reservoir)),
    };
    let mut sv = SubvoxelInfo::default();
    // Faces whose centre lies inside a particle although both voxels are fluid (counted; closed
    // only with `subvoxel_close_covered_faces`).
    let closed_covered = std::cell::Cell::new(0usize);
    let covered = |a: usize, f: [usize; 3]| -> bool {
        let Some(s) = surfaces else {
            return false;
        };
        let node = [0, 1, 2].map(|c| f[c] as f64 + if c == a { 0.0 } else { 0.5 });
        let inside = s.crossing(&frame, node, a, true) == Crossing::Inside;
        if inside {
            closed_covered.set(closed_covered.get() + 1);
        }
        inside
    };
    let min_theta = params.subvoxel_min_fraction;
    // Wall coefficient of a closed stencil arm: the staircase value, or 1/θ from the analytic
    // surfaces (Shortley–Weller, see `subvoxel`), which equals 2 / 1 for θ = ½ / 1.
    let mut wall = |a: usize, f: [usize; 3], b: usize, up: bool, staircase: f64| -> f64 {
        let Some(s) = surfaces else {
            return staircase;
        };
        let node = [0, 1, 2].map(|c| f[c] as f64 + if c == a { 0.0 } else { 0.5 });
        match s.crossing(&frame, node, b, up) {
            Crossing::At(t) => {
                sv.walls += 1;
                let t = if t < min_theta {
                    sv.clamped += 1;
                    min_theta
                } else {
                    t
                };
                sv.mean_theta += t;
                1.0 / t
            }
            Crossing::Missed => {
                sv.missed += 1;
                staircase
            }
            Crossing::Inside => {
                sv.inside += 1;
                staircase
            }
        }
    };
    // A face is open when both of its voxels are fluid (the voxel mask).
    let open_by_mask = |sys: &System, a: usize, f: [usize; 3]| -> bool {
        match sys.face_cells(a, f) {
            (Some(l), Some(h)) => sys.is_fluid(Some(l)) && sys.is_fluid(Some(h)),
            (Some(l), None) => sys.is_fluid(Some(l)),
            (None, _) => false,
        }
    };
    // Sub-voxel walls: a node closer than θ_min/2 to the surface along an arm to a closed
    // neighbour is closed (u = 0 at the node, error ≤ θ h of the arm); between θ_min/2 and
    // θ_min the wall is moved out to θ_min (error ≤ (θ_min − θ) h): either way at most
    // θ_min/2, without diagonal entries above 1/θ_min.
    let closed_near = std::cell::Cell::new(0usize);
    let near_wall = |sys: &System, op: &Stencil, a: usize, f: [usize; 3]| -> bool {
        let Some(s) = surfaces else {
            return false;
        };
        let node = [0, 1, 2].map(|c| f[c] as f64 + if c == a { 0.0 } else { 0.5 });
        for b in 0..3 {
            for up in [true, false] {
                let Some(g) = op.neighbour(f, b, up) else {
                    continue;
                };
                let inlet_plane =
                    boundary == BoundaryKind::InletOutlet && b == a && a == flow && g[a] == 0;
                if g == f || inlet_plane || open_by_mask(sys, a, g) {
                    continue;
                }
                if let Crossing::At(t) = s.crossing(&frame, node, b, up) {
                    if t < 0.5 * min_theta {
                        closed_near.set(closed_near.get() + 1);
                        return true;
                    }
                }
            }
        }
        false
    };
    // Dirichlet inlet value of a closed face (1 in lattice units on the inlet plane).
    let inlet = |a: usize, f: [usize; 3]| -> f64 {
        if boundary == BoundaryKind::InletOutlet && a == flow && f[a] == 0 {
            1.0
        } else {
            0.0
        }
    };
    for a in 0..3 {
        let cs = comp_shape[a];
        let mut op = Stencil::identity(cs, periodic);
        for k in 0..cs[2] {
            for j in 0..cs[1] {
                for i in 0..cs[0] {
                    let f = [i, j, k];
                    let act = open_by_mask(&sys, a, f)
                        && !(params.subvoxel_close_covered_faces && covered(a, f))
                        && !near_wall(&sys, &op, a, f);
                    let fi = op.index(i, j, k);
                    op.active[fi] = act;
                }
            }
        }
        let mut rhs_a = vec![0.0; offset[a + 1] - offset[a]];
        for k in 0..cs[2] {
            for j in 0..cs[1] {
                for i in 0..cs[0] {
                    let f = [i, j, k];
                    let fi = op.index(i, j, k);
                    if !op.active[fi] {
                        continue;
                    }
                    let mut diag = 0.0f64;
                    let mut rhs = if boundary == BoundaryKind::Periodic && a == flow {
                        1.0
                    } else {
                        0.0
                    };
                    for b in 0..3 {
                        for up in [true, false] {
                            match op.neighbour(f, b, up) {
                                None => {
                                    // Only the open flow axis ends: the inlet plane is a
                                    // no-slip wall for tangential components at h/2; the
                                    // outlet is zero-gradient; the normal component has no
                                    // missing neighbour below (face 0 exists) and is
                                    // zero-gradient above.
                                    if b != a && !up {
                                        diag += 2.0;
                                    }
                                }
                                Some(g) => {
                                    let gi = op.index(g[0], g[1], g[2]);
                                    if gi == fi {
                                        continue;
                                    }
                                    if op.active[gi] {
                                        diag += 1.0;
                                        if up {
                                            op.w[b][fi] = 1.0;
                                        }
                                    } else if b == a {
                                        let v = inlet(a, g);
                                        // The inlet plane is a given velocity, not a wall.
                                        diag += if v != 0.0 {
                                            1.0
                                        } else {
                                            wall(a, f, b, up, 1.0)
                                        };
                                        rhs += v;
                                    } else {
                                        let (gl, gh) = sys.face_cells(a, g);
                                        let both_solid = !sys.is_fluid(gl) && !sys.is_fluid(gh);
                                        let staircase = if both_solid {
                                            2.0
                                        } else {
                                            params.edge_wall_coefficient
                                        };
                                        diag += wall(a, f, b, up, staircase);
                                    }
                                }
                            }
                        }
                    }
                    op.diag[fi] = diag as f32;
                    rhs_a[fi] = rhs;
                }
            }
        }
        for (d, v) in sys.rhs[offset[a]..offset[a + 1]].iter_mut().zip(&rhs_a) {
            *d = *v as f32;
        }
        // The couplings are all 1 between open faces (walls only change the diagonal): derive
        // them from the open-face mask instead of storing 3 × f32 per face.
        op.use_unit_weights();
        sys.mg.push(Multigrid::new(op, &params.multigrid));
    }
    sv.closed = closed_covered.get();
    sv.closed_near = closed_near.get();
    if surfaces.is_some() {
        // A fluid cell left without any open face (all closed above) has no continuity
        // equation: treat it as solid (identity pressure row), and count it.
        let isolated: Vec<usize> = fluid_cells(&sys)
            .filter(|&(c, _)| {
                !(0..3).any(|a| {
                    let op = sys.mg[a].fine();
                    cell_faces(&sys, c, a).iter().any(|&fi| op.active[fi])
                })
            })
            .map(|(_, ci)| ci)
            .collect();
        sv.isolated = isolated.len();
        for ci in isolated {
            sys.fluid[ci] = false;
            sys.rhs[offset[3] + ci] = 0.0;
        }
    }
    let pressure = match params.pressure {
        PressurePreconditioner::Auto => {
            if schur::domain_hydraulic_radii(n, periodic, &sys.fluid)
                > schur::AUTO_DOMAIN_HYDRAULIC_RADII
            {
                PressurePreconditioner::Bfbt
            } else {
                PressurePreconditioner::Identity
            }
        }
        p => p,
    };
    match pressure {
        PressurePreconditioner::Auto | PressurePreconditioner::Identity => {
            sys.p_scale = vec![1.0; sys.cells()]
        }
        PressurePreconditioner::Diagonal => sys.p_scale = schur_diagonal(&sys),
        PressurePreconditioner::Bfbt => {
            sys.bfbt = Some(Bfbt::new(n, periodic, sys.velocity_ops(), &params.bfbt));
        }
    }
    if boundary == BoundaryKind::InletOutlet {
        // Continuity of the first cell layer: Gᵀu + (inlet flux) = 0 ⇒ rhs = −U_in.
        let po = offset[3];
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let c = [i, j, k];
                    let ci = cell_index(n, c);
                    if c[flow] == 0 && sys.fluid[ci] {
                        sys.rhs[po + ci] = -1.0;
                    }
                }
            }
        }
    }
    sys.pack();
    let info = surfaces.map(|_| {
        if sv.walls > 0 {
            sv.mean_theta /= sv.walls as f64;
        }
        sv
    });
    (sys, info)
}

/// Lattice superficial velocity: total flow-direction flux over all face layers (compact `x`).
fn lattice_superficial(sys: &System, flow: usize, x: &[f64]) -> f64 {
    let ua = &x[sys.coff[flow]..sys.coff[flow + 1]];
    let mut total = linalg::sum(ua);
    let layers = sys.comp_shape[flow][flow];
    if !sys.periodic[flow] {
        // Face 0 (the inlet, not an unknown) carries U_in = 1 over the whole section.
        let section = sys.cells() / sys.n[flow];
        total += section as f64;
        return total / ((layers * section) as f64);
    }
    total / sys.cells() as f64
}

/// Mean fluid pressure of cell layer `layer` along `flow` (compact `p`: the fluid cells).
fn layer_pressure(sys: &System, flow: usize, layer: usize, p: &[f64]) -> f64 {
    let n = sys.n;
    let (mut s, mut m) = (0.0, 0usize);
    sys.packed[3].for_each(|q, ci| {
        let c = [ci % n[0], (ci / n[0]) % n[1], ci / (n[0] * n[1])];
        if c[flow] == layer {
            s += p[q];
            m += 1;
        }
    });
    if m == 0 {
        0.0
    } else {
        s / m as f64
    }
}

/// ‖b − K x‖ / ‖b‖ of a compact `x` (the rows left out are identities with zero right-hand
/// side and zero solution, so they add nothing). `t` is a work vector, reused between calls
/// (a fresh one would cost page faults every time).
fn true_residual(sys: &System, x: &[f64], t: &mut Vec<f64>) -> f64 {
    let o = sys.coff;
    t.resize(o[4], 0.0);
    sys.apply(x, t);
    let mut sq = 0.0;
    let mut bsq = 0.0;
    for b in 0..4 {
        let rhs = &sys.rhs[o[b]..o[b + 1]];
        let tb = &mut t[o[b]..o[b + 1]];
        tb.par_iter_mut()
            .zip(rhs.par_iter())
            .for_each(|(a, r)| *a = *r as f64 - *a);
        sq += linalg::dot(tb, tb);
        // Integers: exact in any order.
        bsq += rhs
            .par_iter()
            .map(|&v| (v as f64) * (v as f64))
            .sum::<f64>();
    }
    (sq / bsq).sqrt()
}

fn validate(request: &FlowRequest<'_>) -> Result<()> {
    let g: &VoxelGrid = request.grid;
    let bad = |m: String| Err(Error::Usage(format!("native Stokes solver: {m}")));
    if g.shape.contains(&0) || g.solid.len() != g.shape.iter().product::<usize>() {
        return bad(format!(
            "grid shape {:?} does not match {} voxels",
            g.shape,
            g.solid.len()
        ));
    }
    if request.fluid.len() != g.solid.len() {
        return bad(format!(
            "fluid mask has {} cells, the grid {}",
            request.fluid.len(),
            g.solid.len()
        ));
    }
    for (name, v) in [
        ("viscosity_pa_s", request.viscosity_pa_s),
        ("density_kg_m3", request.density_kg_m3),
        ("reynolds", request.reynolds),
        ("voxel_size_m", g.voxel_size_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(format!("{name} must be a positive number, got {v}"));
        }
    }
    if request.boundary == BoundaryKind::InletOutlet && request.reservoir_voxels == 0 {
        return bad(
            "inlet-outlet flow needs reservoir_voxels >= 1 (set [flow] reservoir_voxels)".into(),
        );
    }
    if !request.fluid.iter().any(|&f| f) {
        return Err(Error::Stage {
            stage: "flow".into(),
            message: format!("no fluid voxels to solve along {}", request.direction),
        });
    }
    if request.boundary == BoundaryKind::Periodic && request.fluid.iter().all(|&f| f) {
        return Err(Error::Stage {
            stage: "flow".into(),
            message: "the image has no solid voxel: periodic permeability is infinite".into(),
        });
    }
    Ok(())
}

/// Open layers added at each end of the flow axis: the request's reservoirs for an
/// inlet-outlet drive, none for a periodic one.
fn reservoir_layers(request: &FlowRequest<'_>) -> usize {
    if request.boundary == BoundaryKind::InletOutlet {
        request.reservoir_voxels
    } else {
        0
    }
}

/// Solve one request. `kept` is the engine's kept system: used when it fits the request,
/// replaced by this request's system when `keep` is set and the boundary is periodic, and
/// emptied otherwise.
fn solve_stokes(
    request: &FlowRequest<'_>,
    params: &StokesParams,
    surfaces: Option<&SolidSurfaces>,
    keep: bool,
    kept: &mut Option<KeptSystem>,
) -> Result<(FlowField, FlowSolveInfo)> {
    validate(request)?;
    if let Some(s) = surfaces {
        if s.shape() != request.grid.shape {
            return Err(Error::Usage(format!(
                "native Stokes solver: the sub-voxel surfaces belong to a {:?} grid, the request's grid is {:?}",
                s.shape(),
                request.grid.shape
            )));
        }
        let m = params.subvoxel_min_fraction;
        if !(m > 0.0 && m <= 0.5) {
            return Err(Error::Usage(format!(
                "native Stokes solver: subvoxel_min_fraction must be in (0, 0.5], got {m}"
            )));
        }
    }
    let t0 = Instant::now();
    let grid = request.grid;
    let flow = request.direction.index();
    let reservoir = reservoir_layers(request);
    let periodic_drive = request.boundary == BoundaryKind::Periodic;
    let fits = |k: &KeptSystem| {
        periodic_drive && k.sys.n == grid.shape && k.fluid.as_slice() == request.fluid
    };
    let reused = kept.as_ref().is_some_and(fits);
    if !reused {
        // Free the old system before building the new one.
        *kept = None;
        let (sys, subvoxel) = build_system(
            request.fluid,
            grid.shape,
            flow,
            request.boundary,
            reservoir,
            params,
            surfaces,
        );
        *kept = Some(KeptSystem {
            fluid: if keep && periodic_drive {
                request.fluid.to_vec()
            } else {
                Vec::new()
            },
            sys,
            subvoxel,
        });
    }
    let solved = {
        let k = kept.as_mut().expect("a system was kept or built above");
        if reused {
            k.sys.drive_periodic(flow);
        }
        let setup_s = t0.elapsed().as_secs_f64();
        solve_system(request, params, &k.sys, &k.subvoxel, t0, setup_s, reused)
    };
    if !(keep && periodic_drive) {
        *kept = None;
    }
    solved
}

/// MINRES on a built system, then the field in SI units and the solve record.
fn solve_system(
    request: &FlowRequest<'_>,
    params: &StokesParams,
    sys: &System,
    subvoxel: &Option<SubvoxelInfo>,
    t0: Instant,
    setup_s: f64,
    reused: bool,
) -> Result<(FlowField, FlowSolveInfo)> {
    let grid = request.grid;
    let flow = request.direction.index();
    let reservoir = reservoir_layers(request);

    let nf = grid.shape[flow];
    let (lo_layer, hi_layer) = (
        reservoir.saturating_sub(1),
        (reservoir + nf).min(sys.n[flow] - 1),
    );
    let po = sys.coff[3];
    // The permeability estimate in lattice units, for the change criterion.
    let estimate = |x: &[f64]| -> f64 {
        match request.boundary {
            BoundaryKind::Periodic => lattice_superficial(sys, flow, x),
            BoundaryKind::InletOutlet => {
                let p = &x[po..];
                let dp =
                    layer_pressure(sys, flow, lo_layer, p) - layer_pressure(sys, flow, hi_layer, p);
                if dp != 0.0 {
                    1.0 / dp
                } else {
                    0.0
                }
            }
        }
    };
    let mut x = vec![0.0; sys.coff[4]];
    let mut converged = false;
    let window = params.check_every.max(1);
    let tol = params.tolerance;
    // The estimates of the last `window` + 1 iterations (only tracked near convergence).
    let mut recent: std::collections::VecDeque<(usize, f64)> = std::collections::VecDeque::new();
    // Predicted ratio of the true residual to MINRES' estimate: 0.1 until a true residual
    // has been evaluated (the first one once the estimate is below 10 × tol), then the ratio
    // last seen, so that the extra operator product is spent only where it can pass. The
    // ratio scatters by ±10 % from one iteration to the next (1.7–2.1 at 128³), hence the
    // margin: evaluate where the prediction is below 1.25 × tol.
    let mut ratio = 0.1;
    const PREDICTION_MARGIN: f64 = 1.25;
    let mut residual_work = Vec::new();
    let mut cancelled = false;
    let info = linalg::minres(
        |v, y| sys.apply(v, y),
        |r, z| sys.precondition(r, z),
        sys.rhs.iter().map(|&v| v as f64).collect(),
        &mut x,
        params.max_iterations,
        |it, xk, rel| {
            if super::cancel::requested() {
                cancelled = true;
                return Control::Stop;
            }
            if rel >= 100.0 * tol {
                recent.clear();
                return Control::Continue;
            }
            recent.push_back((it, estimate(xk)));
            if recent.len() > window + 1 {
                recent.pop_front();
            }
            let (Some(&(it0, k0)), Some(&(_, k))) = (recent.front(), recent.back()) else {
                return Control::Continue;
            };
            let change = ((k - k0) / k).abs();
            if it0 + window != it
                || change.is_nan()
                || change >= tol
                || rel * ratio >= PREDICTION_MARGIN * tol
            {
                return Control::Continue;
            }
            // Candidate: confirm with the true residual ‖b − K x‖/‖b‖ (one extra product).
            let true_rel = true_residual(sys, xk, &mut residual_work);
            if true_rel < tol {
                converged = true;
                Control::Stop
            } else {
                if rel > 0.0 {
                    ratio = true_rel / rel;
                }
                Control::Continue
            }
        },
    );
    if cancelled {
        return Err(Error::Interrupted);
    }
    let true_rel = true_residual(sys, &x, &mut residual_work);
    drop(residual_work);
    // MINRES also stops when its Krylov space is exhausted (β = 0: the exact solution, e.g.
    // a straight duct in 1–2 iterations), possibly before the first check.
    if !converged && info.stopped && true_rel < params.tolerance {
        converged = true;
    }

    // Scale lattice units to SI.
    let h = grid.voxel_size_m;
    let mu = request.viscosity_pa_s;
    let length = nf as f64 * h;
    // U = Re ν / L (see the module doc); periodic: the fluid-mean (interstitial) velocity.
    let target_u = request.reynolds * mu / (request.density_kg_m3 * length);
    let fluid_fraction = sys.fluid.iter().filter(|f| **f).count() as f64 / sys.cells() as f64;
    let target_us = match request.boundary {
        BoundaryKind::Periodic => target_u * fluid_fraction,
        BoundaryKind::InletOutlet => target_u,
    };
    let u_lat = lattice_superficial(sys, flow, &x);
    let (vel_scale, p_scale, boundary) = match request.boundary {
        BoundaryKind::Periodic => {
            if u_lat.is_nan() || u_lat <= 0.0 || !u_lat.is_finite() {
                return Err(Error::Stage {
                    stage: "flow".into(),
                    message: format!(
                        "no flow along {} (superficial velocity {u_lat:e} in lattice units): the pore space does not percolate",
                        request.direction
                    ),
                });
            }
            let g = target_us * mu / (u_lat * h * h);
            (
                g * h * h / mu,
                g * h,
                FlowBoundary::Periodic {
                    pressure_gradient_pa_m: g,
                },
            )
        }
        BoundaryKind::InletOutlet => {
            let ps = mu * target_us / h;
            let p = &x[po..];
            let dp = (layer_pressure(sys, flow, lo_layer, p)
                - layer_pressure(sys, flow, hi_layer, p))
                * ps;
            (
                target_us,
                ps,
                FlowBoundary::InletOutlet {
                    inlet_velocity_m_s: target_us,
                    reservoir_voxels: reservoir,
                    pressure_drop_pa: dp,
                    measured_length_m: (hi_layer - lo_layer) as f64 * h,
                },
            )
        }
    };
    // Back to the full grids for the field (the compact solution's zeros put back).
    let x = sys.expand(&x);
    let n = sys.n;
    let mut faces: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (a, out) in faces.iter_mut().enumerate() {
        let mut fs = n;
        fs[a] += 1;
        let cs = sys.comp_shape[a];
        let ua = &x[sys.offset[a]..sys.offset[a + 1]];
        let mut v = vec![0.0; fs.iter().product()];
        // One face plane per task.
        v.par_chunks_mut(fs[0] * fs[1])
            .enumerate()
            .for_each(|(k, plane)| {
                for j in 0..fs[1] {
                    for i in 0..fs[0] {
                        let mut f = [i, j, k];
                        let val = if !sys.periodic[a] && f[a] == 0 {
                            // Inlet face (lattice value 1 where the first cell is fluid).
                            if sys.fluid[cell_index(n, f)] {
                                1.0
                            } else {
                                0.0
                            }
                        } else {
                            if f[a] == cs[a] {
                                f[a] = 0; // periodic copy: face n equals face 0
                            }
                            ua[f[0] + cs[0] * (f[1] + cs[1] * f[2])]
                        };
                        plane[i + fs[0] * j] = val * vel_scale;
                    }
                }
            });
        *out = v;
    }
    let mut pressure: Vec<f64> = x[sys.offset[3]..]
        .iter()
        .zip(&sys.fluid)
        .map(|(p, &f)| if f { p * p_scale } else { 0.0 })
        .collect();
    if request.boundary == BoundaryKind::Periodic {
        // The periodic pressure is defined up to a constant: report it with zero fluid mean.
        let nfl = sys.fluid.iter().filter(|f| **f).count().max(1) as f64;
        let mean = pressure.iter().sum::<f64>() / nfl;
        pressure.iter_mut().zip(&sys.fluid).for_each(|(p, &f)| {
            if f {
                *p -= mean
            }
        });
    }
    let mut periodic = sys.periodic;
    if request.boundary == BoundaryKind::Periodic {
        periodic = [true; 3];
    }
    let field = FlowField {
        direction: request.direction,
        shape: n,
        voxel_size_m: h,
        viscosity_pa_s: mu,
        periodic,
        fluid: sys.fluid.clone(),
        face_velocity_m_s: faces,
        pressure_pa: pressure,
        boundary,
    };
    let mut extra = serde_json::Map::new();
    extra.insert(
        "method".into(),
        if params.multigrid.f32_work {
            "MAC finite volumes, MINRES (f64) + aggregation-multigrid W-cycle (f32 work vectors)"
        } else {
            "MAC finite volumes, MINRES + aggregation-multigrid W-cycle, f64"
        }
        .into(),
    );
    extra.insert(
        "pressure_preconditioner".into(),
        if sys.bfbt.is_some() {
            "bfbt"
        } else if params.pressure == PressurePreconditioner::Diagonal {
            "diagonal"
        } else {
            "identity"
        }
        .into(),
    );
    extra.insert(
        "walls".into(),
        if subvoxel.is_some() {
            "sub-voxel (analytic surfaces, Shortley-Weller 1/theta)"
        } else {
            "staircase"
        }
        .into(),
    );
    if let Some(sv) = &subvoxel {
        extra.insert(
            "subvoxel".into(),
            serde_json::to_value(sv).unwrap_or_default(),
        );
    }
    extra.insert("multigrid_levels".into(), (sys.mg[0].depth() as u64).into());
    extra.insert("setup_s".into(), setup_s.into());
    extra.insert("system_reused".into(), reused.into());
    extra.insert(
        "minres_relative_residual".into(),
        info.relative_residual.into(),
    );
    extra.insert(
        "threads".into(),
        (rayon::current_num_threads() as u64).into(),
    );
    extra.insert("permeability_m2".into(), darcy_permeability(&field).into());
    let solve_info = FlowSolveInfo {
        solver: "native".into(),
        cells: sys.fluid.iter().filter(|f| **f).count(),
        iterations: info.iterations,
        converged,
        final_residual: true_rel,
        wall_s: t0.elapsed().as_secs_f64(),
        version: format!("calsim {}", crate::VERSION),
        extra,
    };
    Ok((field, solve_info))
}
