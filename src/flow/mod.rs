//! Native voxel Stokes and diffusion solvers.
//!
//! - [`stokes`]: [`NativeStokes`], the MAC finite-volume creeping-flow solver behind the
//!   [`crate::model::FlowSolver`] trait (name "native"): periodic (body force) and
//!   inlet-outlet (reservoirs) boundary conditions; MINRES with a multigrid block
//!   preconditioner (identity or BFBt pressure block). [`darcy_permeability`] reads K from a field it produced.
//! - [`diffusion`]: [`tortuosity_factor`], the diffusive tortuosity factor τ_f
//!   (TauFactor convention, D_eff = D ε / τ_f), multigrid-preconditioned CG, and
//!   [`effective_transport`] (seed eq. 23–24).
//! - [`operators`]: the matrix-free 7-point operator both are built from.
//! - [`multigrid`]: the geometric-aggregation multigrid preconditioner.
//! - [`jacobi_pair`]: two Jacobi sweeps fused into one pass over memory (its smoother on
//!   large grids).
//! - [`schur`]: [`schur::Bfbt`], the BFBt pressure Schur-complement preconditioner.
//! - [`subvoxel`]: [`SolidSurfaces`], sub-voxel no-slip walls from a packing's analytic
//!   surfaces (Shortley–Weller wall distances), enabled with [`NativeStokes::with_surfaces`].
//! - [`compact`]: [`compact::Packed`], compact storage of the Stokes unknowns (open faces,
//!   fluid cells) for the MINRES vectors.
//! - [`simd`]: [`simd::with_avx2`], runtime AVX2 dispatch of the hot plane kernels.
//! - [`linalg`]: deterministic parallel vector kernels, CG and MINRES.
//! - [`memory`]: [`memory::return_freed_memory`], called after each Stokes and diffusion solve.
//! - [`cancel`]: [`cancel::request`], stopping a running solve from another thread (Ctrl-C in
//!   the Python bindings).
//! - [`params`]: `…Params` / `…Info` structs.
//! - [`real`]: [`real::Real`], `f64` or `f32` work vectors of the kernels.
//!
//! Everything is `f64` arithmetic except the multigrid cycles of the Stokes preconditioner,
//! which run on `f32` vectors ([`MultigridParams::f32_work`]; MINRES stays `f64`) (operator weights stored as exact `f32` integers, except the
//! optional scaled BFBt, whose `f32`-rounded weights only enter a preconditioner, and the
//! sub-voxel wall terms 1/θ, rounded to `f32` once when the operator is built, so the
//! operator MINRES solves is that rounded, still symmetric one), rayon
//! parallel, and bit-identical for any number of threads.

pub mod cancel;
pub mod compact;
pub mod diffusion;
pub mod jacobi_pair;
pub mod linalg;
pub mod memory;
pub mod multigrid;
pub mod operators;
pub mod params;
pub mod real;
pub mod schur;
pub mod simd;
pub mod stokes;
pub mod subvoxel;

pub use diffusion::{
    effective_diffusivity, effective_transport, tortuosity_factor, tortuosity_factor_default,
};
pub use params::{
    BfbtParams, DiffusionInfo, DiffusionParams, MultigridParams, PressurePreconditioner, SideWalls,
    StokesParams,
};
pub use stokes::{darcy_permeability, NativeStokes};
pub use subvoxel::{SolidSurfaces, SubvoxelInfo};
