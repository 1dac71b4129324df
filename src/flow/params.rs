//! Plain parameter and result structs of the native flow and diffusion solvers.
//!
//! - [`MultigridParams`]: the aggregation multigrid preconditioner shared by both solvers.
//! - [`StokesParams`], [`PressurePreconditioner`], [`BfbtParams`]: the MINRES Stokes solve
//!   ([`super::NativeStokes`]).
//! - [`DiffusionParams`], [`SideWalls`], [`DiffusionInfo`]: the diffusive tortuosity factor
//!   ([`super::tortuosity_factor`]).

use serde::{Deserialize, Serialize};

/// Settings of the geometric-aggregation multigrid preconditioner ([`super::multigrid`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultigridParams {
    /// Weighted-Jacobi sweeps before and after each coarse correction.
    pub smoothing_sweeps: usize,
    /// Jacobi damping factor (0 < ω < 1 keeps the preconditioner positive definite); not
    /// used when [`MultigridParams::chebyshev_fraction`] > 0.
    pub jacobi_omega: f64,
    /// 1 = V-cycle, 2 = W-cycle (in 3D a W-cycle costs only ~1.33 fine sweeps per level).
    pub cycle_index: usize,
    /// Over-correction of the piecewise-constant coarse correction (Braess); 1 = none.
    pub coarse_scale: f64,
    /// Coarsen until a level has at most this many nodes; it is then solved exactly (dense Cholesky).
    pub coarsest_nodes: usize,
    /// Cycles per preconditioner application (a stationary iteration; still linear and symmetric).
    pub cycles: usize,
    /// Run the cycle on `f32` work vectors (the Krylov solver stays `f64`): half the memory
    /// traffic. Off by default (the diffusion CG); on for the Stokes velocity and BFBt
    /// pressure-Poisson cycles ([`StokesParams::default`]).
    #[serde(default)]
    pub f32_work: bool,
    /// Depth-dependent smoothing of the fine level: when the hierarchy has more levels than
    /// this, the fine level (only) runs one more sweep before and after the coarse correction
    /// per extra level; 0 = off. Plain aggregation loses a little at every added level, and
    /// the fine level is where extra smoothing pays: on the 256³ random packing (6 levels)
    /// one more fine sweep of the BFBt Poisson cycle cut 90 → 75 MINRES iterations, while
    /// one more sweep on the coarse levels only changed nothing (docs/performance.md).
    #[serde(default)]
    pub fine_sweeps_grow_above_depth: usize,
    /// Chebyshev smoothing: when > 0, the m sweeps of a smoothing step damp with the
    /// reciprocals of the roots of the degree-m Chebyshev polynomial on [2f, 2] (f this
    /// fraction) instead of `jacobi_omega` each (`multigrid::sweep_weights`); 0 = off.
    #[serde(default)]
    pub chebyshev_fraction: f64,
}

impl Default for MultigridParams {
    fn default() -> Self {
        MultigridParams {
            smoothing_sweeps: 2,
            jacobi_omega: 0.8,
            cycle_index: 2,
            coarse_scale: 1.0,
            coarsest_nodes: 512,
            cycles: 1,
            f32_work: false,
            fine_sweeps_grow_above_depth: 0,
            chebyshev_fraction: 0.0,
        }
    }
}

/// Settings of the native Stokes solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StokesParams {
    /// Stop when the relative (preconditioned) residual AND the relative change of the
    /// permeability estimate between two checks are both below this.
    pub tolerance: f64,
    /// MINRES iterations before giving up (reported as `converged = false`, not an error).
    pub max_iterations: usize,
    /// The permeability change of the stop criterion is taken over this many iterations
    /// (and checked every iteration near convergence, see [`super::stokes`]).
    pub check_every: usize,
    /// Wall coefficient for a tangential velocity neighbour that is closed because exactly one
    /// of its two cells is solid (an edge of the solid). 1 (zero velocity at distance h, the
    /// plain MAC rule) is the default: on the Zick & Homsy arrays it is the most accurate of
    /// 1, 1.25, 1.5, 2 (+1.0 % / +1.4 % at N = 32 against +4.3 % / +5.4 % for 1.5, see
    /// docs/validation.md). Faces with both cells solid always use 2 (wall at h/2).
    pub edge_wall_coefficient: f64,
    /// Lower bound of the wall fraction θ of a sub-voxel wall ([`super::subvoxel`]; only used
    /// when the solver has analytic surfaces): the wall term is 1/max(θ, this). A wall almost
    /// on the node would make its diagonal entry unbounded (the node value is then ≈ 0
    /// anyway); bounding it keeps the velocity block's diagonal within 1/this of its
    /// staircase range for the multigrid smoother and the pressure preconditioner.
    pub subvoxel_min_fraction: f64,
    /// With sub-voxel walls: close (zero velocity) the faces whose centre lies inside a
    /// particle although both of their voxels are fluid. Default false (the voxel mask is kept
    /// as it is; see docs/validation.md, "Sub-voxel walls", for the measurement).
    pub subvoxel_close_covered_faces: bool,
    /// Approximation of the pressure Schur complement used in the block preconditioner.
    /// Default `Auto`: on the 128³ random packing BFBt took 80 MINRES iterations and
    /// 107 CPU s against 245 and 180 for the identity; on the dilute SC arrays the identity
    /// is ≈ 3× cheaper (docs/performance.md).
    pub pressure: PressurePreconditioner,
    /// Settings of [`PressurePreconditioner::Bfbt`].
    pub bfbt: BfbtParams,
    pub multigrid: MultigridParams,
}

/// The pressure block of the Stokes block-diagonal preconditioner (see [`super::schur`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PressurePreconditioner {
    /// The identity: exact for the MAC Schur complement in open periodic space.
    Identity,
    /// The diagonal estimate Σ 1/A_ff over a cell's open faces. On a 32³ random-sphere
    /// image it took 150 MINRES iterations against 125 for the identity.
    Diagonal,
    /// BFBt / least-squares commutator, `(GᵀG)⁻¹ GᵀAG (GᵀG)⁻¹` with multigrid pressure
    /// Poisson solves ([`super::schur`]).
    Bfbt,
    /// BFBt when the domain spans more than [`super::schur::AUTO_DOMAIN_HYDRAULIC_RADII`]
    /// hydraulic radii (tortuous packings), the identity otherwise (dilute arrays).
    Auto,
}

/// Settings of the BFBt pressure preconditioner ([`super::schur::Bfbt`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BfbtParams {
    /// α of the added α·I that makes the preconditioner definite on the constant pressure
    /// modes (see [`super::schur`]).
    pub identity_shift: f64,
    /// Scaled BFBt: weight both the Poisson operator and the commutator with D⁻¹, the inverse
    /// diagonal of the velocity operator (`GᵀD⁻¹G` and `GᵀD⁻¹AD⁻¹G`).
    pub scaled: bool,
    /// Multigrid cycle approximating each of the two pressure-Poisson solves.
    pub multigrid: MultigridParams,
}

impl Default for BfbtParams {
    fn default() -> Self {
        BfbtParams {
            identity_shift: 1e-2,
            scaled: false,
            // Three sweeps: on the 48³ random packing 60 MINRES iterations against 75 with two
            // and 110 with one; the scaled variant and α = 1e-3…1e-1 changed nothing there
            // (docs/performance.md).
            // Braess over-correction 1.2 of every coarse correction: on the random packings
            // 8–20 % fewer MINRES iterations at 48³–128³ (80 → 65 at 128³) and the same 90 at
            // 256³, where 1.3 took 95 (docs/performance.md). Safe for MINRES whatever it does
            // to the cycle's definiteness: the BFBt block M·GᵀAG·M + αI is positive definite
            // for any symmetric cycle M (see `super::schur`).
            // Fine sweeps growing above 5 levels: 256³ (6 levels) smooths its fine level 4
            // times, 90 → 75 MINRES iterations; 128³ (5 levels) and below keep 3, where a
            // fourth fine sweep did not pay (docs/performance.md).
            // Chebyshev smoothing on [0.4, 2]: on the random packings 63 → 56 MINRES
            // iterations at 128³ and 75 → 63 at 256³ together with the velocity cycles'
            // (docs/performance.md, "Chebyshev smoothing").
            multigrid: MultigridParams {
                smoothing_sweeps: 3,
                f32_work: true,
                coarse_scale: 1.2,
                fine_sweeps_grow_above_depth: 5,
                chebyshev_fraction: 0.2,
                ..MultigridParams::default()
            },
        }
    }
}

impl Default for StokesParams {
    fn default() -> Self {
        StokesParams {
            tolerance: 1e-5,
            max_iterations: 4000,
            check_every: 5,
            edge_wall_coefficient: 1.0,
            subvoxel_min_fraction: 0.1,
            subvoxel_close_covered_faces: false,
            pressure: PressurePreconditioner::Auto,
            bfbt: BfbtParams::default(),
            // f32 cycles: on the 64³ and 128³ random packings the same MINRES iterations and
            // k within 5e-14 relative of f64 cycles, at 0.8× the CPU time (docs/performance.md).
            // Chebyshev smoothing on [0.4, 2], as the BFBt cycles (see there).
            multigrid: MultigridParams {
                f32_work: true,
                chebyshev_fraction: 0.2,
                ..MultigridParams::default()
            },
        }
    }
}

/// Boundary condition on the four sides parallel to the diffusion direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SideWalls {
    /// Zero flux through the side faces (TauFactor's default; right for any image).
    NoFlux,
    /// Periodic sides (matches the Stokes solver's lateral periodicity; for periodic images).
    Periodic,
}

/// Settings of the diffusive tortuosity-factor solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiffusionParams {
    /// Stop when the relative residual AND the relative change of τ between checks are below this.
    pub tolerance: f64,
    /// Conjugate-gradient iterations before giving up (reported as `converged = false`).
    pub max_iterations: usize,
    /// Iterations between two τ-change checks.
    pub check_every: usize,
    pub side_walls: SideWalls,
    pub multigrid: MultigridParams,
}

impl Default for DiffusionParams {
    fn default() -> Self {
        DiffusionParams {
            tolerance: 1e-5,
            max_iterations: 2000,
            check_every: 2,
            side_walls: SideWalls::NoFlux,
            // One sweep: on the 200³ random packing 15 CG iterations in 10.5 CPU-s against
            // 12 iterations in 12.3 CPU-s with two (docs/performance.md).
            multigrid: MultigridParams {
                smoothing_sweeps: 1,
                ..MultigridParams::default()
            },
        }
    }
}

/// Result of a tortuosity-factor solve (TauFactor convention, see [`super::diffusion`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiffusionInfo {
    /// τ_f = ε D / D_eff (∞ when no fluid path joins the two faces).
    pub tau_factor: f64,
    /// ε: fluid fraction of the whole image (all cells marked fluid in the input mask).
    pub porosity: f64,
    /// Effective transport ratio D_eff / D = ε / τ_f (seed eq. 23–24 with the diffusive τ_f).
    pub effective_porosity: f64,
    pub iterations: usize,
    pub converged: bool,
    /// Final relative residual ‖b − A c‖ / ‖b‖.
    pub residual: f64,
    pub wall_s: f64,
    /// Concentration per cell (x fastest), 1 at the low face, 0 at the high face; 0 in solid
    /// and in fluid not connected to either face.
    pub concentration: Vec<f64>,
}
