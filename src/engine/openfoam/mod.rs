//! The OpenFOAM engine (v1912): the flow solve (`simpleFoam`) — prepare a case from pore
//! voxels, run it, parse the result back into a [`crate::model::FlowField`] — and the
//! diffusion check (`laplacianFoam`) of the native tortuosity factor.
//!
//! - [`case`]: the case directory (`constant/polyMesh` from voxels, dictionaries
//!   from the tera templates in `templates/openfoam/`, `Allrun`). Prepare step.
//! - [`log`]: what calsim reads from `log.simpleFoam` (pressure gradient,
//!   convergence, iterations, residuals). Parse step, testable on stored logs.
//! - [`solver`]: [`OpenFoamSolver`], the [`crate::model::FlowSolver`] that runs
//!   `checkMesh` (requiring `Mesh OK.`), `simpleFoam` (serial, or `decomposePar` +
//!   `mpirun` + `reconstructPar`) and converts `phi` and `p` to a field.
//! - [`diffusion`]: the diffusive tortuosity factor τ_f by `laplacianFoam` on the same voxel
//!   mesh (templates in `templates/openfoam/diffusion/`), in the native solver's convention:
//!   [`tortuosity_factor_openfoam`].

pub mod case;
pub mod diffusion;
pub mod log;
pub mod solver;

pub use diffusion::{tortuosity_factor_openfoam, OpenFoamDiffusion, OpenFoamDiffusionInfo};
pub use solver::OpenFoamSolver;
