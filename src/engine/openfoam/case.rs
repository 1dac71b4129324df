//! Writing an OpenFOAM case directory from pore voxels (the prepare step).
//!
//! Layout (runnable by hand with `./Allrun`):
//!
//! ```text
//! CASE/constant/polyMesh/{points,faces,owner,neighbour,boundary}   from the voxels
//! CASE/constant/{transportProperties,turbulenceProperties,fvOptions}
//! CASE/system/{controlDict,fvSchemes,fvSolution,decomposeParDict}
//! CASE/0/{U,p}
//! CASE/Allrun
//! ```
//!
//! Periodic drive: all axes cyclic, `meanVelocityForce` holds the mean fluid
//! velocity at `Ubar = Re·ν/L` (L = domain length along the flow). Inlet-outlet:
//! `reservoir_voxels` open layers are added at both ends of the flow axis, the
//! inlet has a uniform velocity `Re·ν/L` (L = porous length), the outlet a fixed
//! pressure; lateral sides cyclic.

use crate::io::openfoam::mesh::{self, MeshParams, PatchKind, VoxelMesh};
use crate::model::{Axis, BoundaryKind, VoxelGrid};
use crate::{Error, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The tera templates, embedded so the binary needs no data files.
pub const TEMPLATES: &[(&str, &str)] = &[
    (
        "controlDict",
        include_str!("../../../templates/openfoam/controlDict"),
    ),
    (
        "fvSchemes",
        include_str!("../../../templates/openfoam/fvSchemes"),
    ),
    (
        "fvSolution",
        include_str!("../../../templates/openfoam/fvSolution"),
    ),
    (
        "decomposeParDict",
        include_str!("../../../templates/openfoam/decomposeParDict"),
    ),
    (
        "transportProperties",
        include_str!("../../../templates/openfoam/transportProperties"),
    ),
    (
        "turbulenceProperties",
        include_str!("../../../templates/openfoam/turbulenceProperties"),
    ),
    (
        "fvOptions",
        include_str!("../../../templates/openfoam/fvOptions"),
    ),
    ("U", include_str!("../../../templates/openfoam/U")),
    ("p", include_str!("../../../templates/openfoam/p")),
    ("Allrun", include_str!("../../../templates/openfoam/Allrun")),
];

/// Settings of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseParams {
    pub direction: Axis,
    pub boundary: BoundaryKind,
    pub reservoir_voxels: usize,
    pub viscosity_pa_s: f64,
    pub density_kg_m3: f64,
    pub reynolds: f64,
    pub max_iterations: usize,
    /// residualControl for p and U.
    pub residual: f64,
    /// Under-relaxation factor of the U equation.
    pub u_relaxation: f64,
    /// MPI ranks (1 = serial).
    pub ranks: usize,
    /// writeFormat binary (else ascii).
    pub binary: bool,
}

/// A written case and what is needed to read its result back.
#[derive(Debug, Clone)]
pub struct PreparedCase {
    pub dir: PathBuf,
    pub mesh: VoxelMesh,
    /// Shape and fluid mask of the solve grid (with reservoirs for inlet-outlet).
    pub shape: [usize; 3],
    pub fluid: Vec<bool>,
    pub periodic: [bool; 3],
    /// Mean fluid velocity (periodic) or inlet velocity (inlet-outlet), m/s.
    pub drive_velocity_m_s: f64,
    pub ranks: usize,
}

#[derive(Serialize)]
struct PatchCtx {
    name: String,
    kind: &'static str,
}

/// The solve grid: the fluid mask, with open reservoir layers for inlet-outlet.
pub fn solve_grid(
    grid: &VoxelGrid,
    fluid: &[bool],
    params: &CaseParams,
) -> ([usize; 3], Vec<bool>) {
    if params.boundary == BoundaryKind::Periodic || params.reservoir_voxels == 0 {
        return (grid.shape, fluid.to_vec());
    }
    let a = params.direction.index();
    let r = params.reservoir_voxels;
    let mut shape = grid.shape;
    shape[a] += 2 * r;
    let [nx, ny, _] = shape;
    let mut out = vec![true; shape[0] * shape[1] * shape[2]];
    for (v, &f) in fluid.iter().enumerate() {
        let mut c = grid.coords(v);
        c[a] += r;
        out[c[0] + nx * (c[1] + ny * c[2])] = f;
    }
    (shape, out)
}

fn write(path: &Path, text: &str) -> Result<()> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).map_err(|e| Error::io(p, e))?;
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Write the case for `fluid` (connected pore voxels of `grid`) into `dir`,
/// replacing anything there.
pub fn write_case(
    dir: &Path,
    grid: &VoxelGrid,
    fluid: &[bool],
    params: &CaseParams,
) -> Result<PreparedCase> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let a = params.direction.index();
    let (shape, solve_fluid) = solve_grid(grid, fluid, params);
    let periodic_flow = params.boundary == BoundaryKind::Periodic;
    let mut periodic = [true; 3];
    periodic[a] = periodic_flow;
    let h = grid.voxel_size_m;
    let mut origin = grid.origin_m;
    if !periodic_flow {
        origin[a] -= params.reservoir_voxels as f64 * h;
    }
    let m = mesh::build(
        &solve_fluid,
        shape,
        h,
        origin,
        MeshParams {
            periodic,
            inlet_outlet_axis: (!periodic_flow).then_some(a),
        },
    );
    m.write(&dir.join("constant/polyMesh"))?;

    let nu = params.viscosity_pa_s / params.density_kg_m3;
    let length = grid.shape[a] as f64 * h;
    let drive = params.reynolds * nu / length;
    let mut vec3 = [0.0; 3];
    vec3[a] = drive;
    let ranks = params.ranks.max(1);
    // Slabs along the longest axis.
    let long = (0..3).max_by_key(|&b| shape[b]).unwrap_or(0);
    let mut split = [1usize; 3];
    split[long] = ranks;

    let mut ctx = tera::Context::new();
    ctx.insert("calsim_version", crate::VERSION);
    ctx.insert("max_iterations", &params.max_iterations);
    ctx.insert(
        "write_format",
        if params.binary { "binary" } else { "ascii" },
    );
    ctx.insert("residual", &format!("{:e}", params.residual));
    ctx.insert("u_relaxation", &format!("{}", params.u_relaxation));
    ctx.insert("ranks", &ranks);
    ctx.insert("split", &split);
    ctx.insert("viscosity", &format!("{:e}", params.viscosity_pa_s));
    ctx.insert("density", &format!("{:e}", params.density_kg_m3));
    ctx.insert("nu", &format!("{nu:e}"));
    ctx.insert("reynolds", &format!("{:e}", params.reynolds));
    ctx.insert("length", &format!("{length:e}"));
    let fmt3 = |v: [f64; 3]| v.map(|x| format!("{x:e}"));
    ctx.insert("ubar", &fmt3(vec3));
    ctx.insert("inlet_u", &fmt3(vec3));
    let patches: Vec<PatchCtx> = m
        .patches
        .iter()
        .map(|p| PatchCtx {
            name: p.name.clone(),
            kind: match p.kind {
                PatchKind::Wall => "wall",
                PatchKind::Cyclic { .. } => "cyclic",
                PatchKind::Patch => "patch",
            },
        })
        .collect();
    ctx.insert("patches", &patches);
    let bc = if periodic_flow {
        format!(
            "periodic along {}, meanVelocityForce at Re = {:e}",
            params.direction, params.reynolds
        )
    } else {
        format!(
            "inlet-outlet along {} with {} reservoir voxels, inlet velocity at Re = {:e}",
            params.direction, params.reservoir_voxels, params.reynolds
        )
    };
    ctx.insert(
        "description",
        &format!(
            "{} fluid cells of {}x{}x{} voxels ({:e} m), {bc}",
            m.cells.len(),
            shape[0],
            shape[1],
            shape[2],
            h
        ),
    );

    let mut tera = tera::Tera::default();
    for (name, text) in TEMPLATES {
        tera.add_raw_template(name, text)
            .map_err(|e| Error::stage("flow", format!("OpenFOAM template {name}: {e}")))?;
    }
    let render = |name: &str| {
        tera.render(name, &ctx)
            .map_err(|e| Error::stage("flow", format!("OpenFOAM template {name}: {e:?}")))
    };
    for (name, sub) in [
        ("controlDict", "system"),
        ("fvSchemes", "system"),
        ("fvSolution", "system"),
        ("decomposeParDict", "system"),
        ("transportProperties", "constant"),
        ("turbulenceProperties", "constant"),
        ("U", "0"),
        ("p", "0"),
    ] {
        write(&dir.join(sub).join(name), &render(name)?)?;
    }
    if periodic_flow {
        write(&dir.join("constant/fvOptions"), &render("fvOptions")?)?;
    }
    let allrun = dir.join("Allrun");
    write(&allrun, &render("Allrun")?)?;
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&allrun, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| Error::io(&allrun, e))?;
    }
    Ok(PreparedCase {
        dir: dir.to_path_buf(),
        mesh: m,
        shape,
        fluid: solve_fluid,
        periodic,
        drive_velocity_m_s: drive,
        ranks,
    })
}
