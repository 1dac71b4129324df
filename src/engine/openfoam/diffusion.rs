//! The diffusive tortuosity factor τ_f from OpenFOAM's `laplacianFoam`: the external check of
//! the native solver of [`crate::flow::diffusion`], on the voxel mesh the flow engine writes.
//!
//! Prepare, run and parse in one place (the case is small and has one field):
//!
//! - [`write_diffusion_case`]: `constant/polyMesh` from the pore voxels connected to both ends
//!   along the axis (isolated pores would leave the matrix singular; pores that reach only one
//!   end carry no flux at the solution, so dropping them does not change τ_f), no periodic
//!   sides, `inlet` / `outlet` on the image's end faces; dictionaries from the tera templates
//!   in `templates/openfoam/diffusion/`; `Allrun`.
//! - [`LaplacianFoamLog`]: the last `Solving for T` line (iterations, final residual).
//! - [`tortuosity_from_case`]: reads the ASCII cell values of `T` and forms the end fluxes as
//!   OpenFOAM does for a fixedValue patch, `DT (T_P − T_b) / (h/2) · h²` per face.
//! - [`OpenFoamDiffusion`]: the settings and the whole solve (`checkMesh`, requiring
//!   `Mesh OK.`, then `laplacianFoam`); [`tortuosity_factor_openfoam`] with the defaults.
//!
//! The convention is the native one (TauFactor's): T = 1 / 0 fixed on the planes just outside
//! the image, so L = N h; zero gradient on solid walls and on the four sides (the native
//! [`crate::flow::SideWalls::NoFlux`]); DT = 1; `ddtSchemes steadyState`, one time step, one
//! PCG/DIC solve to a tight tolerance. Then `τ_f = ε A ΔC / (J L)` with ε the pore fraction of
//! the whole image, A the full cross-section and J the mean of inlet and outlet fluxes.

use crate::engine::runner::{run, ExternalCommand};
use crate::engine::tools;
use crate::io::openfoam::field::{latest_time_dir, read_field};
use crate::io::openfoam::mesh::{self, MeshParams, VoxelMesh};
use crate::model::{Axis, VoxelGrid};
use crate::pore::connectivity::connected_fluid;
use crate::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The tera templates of the diffusion case, embedded so the binary needs no data files.
pub const TEMPLATES: &[(&str, &str, &str)] = &[
    (
        "controlDict",
        "system",
        include_str!("../../../templates/openfoam/diffusion/controlDict"),
    ),
    (
        "fvSchemes",
        "system",
        include_str!("../../../templates/openfoam/diffusion/fvSchemes"),
    ),
    (
        "fvSolution",
        "system",
        include_str!("../../../templates/openfoam/diffusion/fvSolution"),
    ),
    (
        "transportProperties",
        "constant",
        include_str!("../../../templates/openfoam/diffusion/transportProperties"),
    ),
    (
        "T",
        "0",
        include_str!("../../../templates/openfoam/diffusion/T"),
    ),
    (
        "Allrun",
        "",
        include_str!("../../../templates/openfoam/diffusion/Allrun"),
    ),
];

/// The diffusivity written to `transportProperties` (m²/s).
const DT: f64 = 1.0;

/// Settings of the OpenFOAM diffusion solve.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenFoamDiffusion {
    /// PCG tolerance on OpenFOAM's normalised residual (relTol 0).
    pub tolerance: f64,
    /// PCG iterations before giving up (OpenFOAM's own default is 1000; DIC-PCG needs more
    /// iterations the larger the image).
    pub max_iterations: usize,
    /// Wall-clock limit per command.
    pub timeout: Duration,
}

impl Default for OpenFoamDiffusion {
    fn default() -> Self {
        OpenFoamDiffusion {
            tolerance: 1e-12,
            max_iterations: 20_000,
            timeout: Duration::from_secs(3600),
        }
    }
}

/// Result of one OpenFOAM tortuosity-factor solve (SI; DT = 1 m²/s, ΔC = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenFoamDiffusionInfo {
    /// τ_f = ε A ΔC / (J L) (∞ when no pore path joins the two ends).
    pub tau_factor: f64,
    /// ε: pore fraction of the whole image.
    pub porosity: f64,
    /// Diffusive flux into the inlet and out of the outlet, m³/s (equal at convergence).
    pub inlet_flux: f64,
    pub outlet_flux: f64,
    /// Cells of the mesh (pore voxels connected to both ends).
    pub cells: usize,
    /// PCG iterations and final normalised residual of the T solve.
    pub iterations: usize,
    pub final_residual: f64,
    pub wall_s: f64,
}

/// A written diffusion case.
#[derive(Debug, Clone)]
pub struct PreparedDiffusionCase {
    pub dir: PathBuf,
    pub mesh: VoxelMesh,
    pub axis: Axis,
    /// Shape of the image (A and L come from it, not from the mesh).
    pub shape: [usize; 3],
    /// ε of the image.
    pub porosity: f64,
}

fn write(path: &Path, text: &str) -> Result<()> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).map_err(|e| Error::io(p, e))?;
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Write the diffusion case for the pore space of `grid` along `axis` into `dir`, replacing
/// anything there.
pub fn write_diffusion_case(
    dir: &Path,
    grid: &VoxelGrid,
    axis: Axis,
    params: &OpenFoamDiffusion,
) -> Result<PreparedDiffusionCase> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let a = axis.index();
    let fluid = connected_fluid(grid, axis, [false; 3]);
    let porosity = grid.solid.iter().filter(|s| !**s).count() as f64 / grid.len() as f64;
    let m = mesh::build(
        &fluid,
        grid.shape,
        grid.voxel_size_m,
        grid.origin_m,
        MeshParams {
            periodic: [false; 3],
            inlet_outlet_axis: Some(a),
        },
    );
    m.write(&dir.join("constant/polyMesh"))?;

    let mut ctx = tera::Context::new();
    ctx.insert("calsim_version", crate::VERSION);
    ctx.insert("axis", &axis.to_string());
    ctx.insert("tolerance", &format!("{:e}", params.tolerance));
    ctx.insert("max_iterations", &params.max_iterations);
    let patches: Vec<&str> = m.patches.iter().map(|p| p.name.as_str()).collect();
    ctx.insert("patches", &patches);
    let [nx, ny, nz] = grid.shape;
    ctx.insert(
        "description",
        &format!(
            "steady diffusion along {axis} through {} pore cells of {nx}x{ny}x{nz} voxels ({:e} m)",
            m.cells.len(),
            grid.voxel_size_m
        ),
    );
    let mut tera = tera::Tera::default();
    for (name, _, text) in TEMPLATES {
        tera.add_raw_template(name, text)
            .map_err(|e| Error::stage("diffusion", format!("OpenFOAM template {name}: {e}")))?;
    }
    for (name, sub, _) in TEMPLATES {
        let text = tera
            .render(name, &ctx)
            .map_err(|e| Error::stage("diffusion", format!("OpenFOAM template {name}: {e:?}")))?;
        write(&dir.join(sub).join(name), &text)?;
    }
    let allrun = dir.join("Allrun");
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&allrun, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| Error::io(&allrun, e))?;
    }
    Ok(PreparedDiffusionCase {
        dir: dir.to_path_buf(),
        mesh: m,
        axis,
        shape: grid.shape,
        porosity,
    })
}

/// What calsim reads from `log.laplacianFoam`: the last
/// `Solving for T, Initial residual = …, Final residual = r, No Iterations n` line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LaplacianFoamLog {
    pub iterations: usize,
    pub final_residual: Option<f64>,
    /// OpenFOAM version from the banner.
    pub version: Option<String>,
}

impl LaplacianFoamLog {
    /// Take one line of output.
    pub fn line(&mut self, line: &str) {
        let t = line.trim();
        if t.contains("Solving for T,") {
            let after = |key: &str| {
                t.split(key)
                    .nth(1)
                    .and_then(|s| s.split(',').next())
                    .map(str::trim)
            };
            self.final_residual = after("Final residual =").and_then(|s| s.parse().ok());
            self.iterations = after("No Iterations")
                .and_then(|s| s.parse().ok())
                .unwrap_or(0);
        } else if let Some(v) = t
            .split("Version:")
            .nth(1)
            .filter(|_| self.version.is_none())
        {
            let v = v.trim().trim_end_matches('|').trim();
            if !v.is_empty() {
                self.version = Some(v.to_string());
            }
        }
    }
}

/// τ_f of a finished case (parse step): the cell values of `T` in the latest time directory
/// give the inlet and outlet fluxes. `log` supplies the solver's iterations and residual.
pub fn tortuosity_from_case(
    case: &PreparedDiffusionCase,
    log: &LaplacianFoamLog,
) -> Result<OpenFoamDiffusionInfo> {
    let time = latest_time_dir(&case.dir)?;
    // Only the initial field: the solver wrote nothing, and T = 0 would give a false flux.
    if time.file_name().is_some_and(|n| n == "0") {
        return Err(Error::input(
            &case.dir,
            "no solved time directory (only 0/): did laplacianFoam run?",
        ));
    }
    let t_path = time.join("T");
    let t = read_field(&t_path)?;
    let m = &case.mesh;
    let values = t.internal.expand(m.cells.len(), 1);
    if values.len() != m.cells.len() {
        return Err(Error::input(
            &t_path,
            format!("{} values for {} cells", values.len(), m.cells.len()),
        ));
    }
    let h = m.voxel_size_m;
    let a = case.axis.index();
    let n_a = case.shape[a];
    // Per face: DT (T_P − T_b) / (h/2) · h², the fixedValue patch gradient OpenFOAM uses;
    // `sign` turns it into the flux along +axis (into the inlet, out of the outlet).
    let patch_flux = |name: &str, t_b: f64, sign: f64| -> f64 {
        m.patches
            .iter()
            .filter(|p| p.name == name)
            .flat_map(|p| p.start..p.start + p.size)
            .map(|f| sign * DT * (values[m.owner[f] as usize] - t_b) / (0.5 * h) * h * h)
            .sum()
    };
    let inlet_flux = patch_flux("inlet", 1.0, -1.0);
    let outlet_flux = patch_flux("outlet", 0.0, 1.0);
    let j = 0.5 * (inlet_flux + outlet_flux);
    let area = (case.shape.iter().product::<usize>() / n_a) as f64 * h * h;
    let length = n_a as f64 * h;
    let tau_factor = if j > 0.0 {
        case.porosity * area / (j * length)
    } else {
        f64::INFINITY
    };
    Ok(OpenFoamDiffusionInfo {
        tau_factor,
        porosity: case.porosity,
        inlet_flux,
        outlet_flux,
        cells: m.cells.len(),
        iterations: log.iterations,
        final_residual: log.final_residual.unwrap_or(f64::NAN),
        wall_s: 0.0,
    })
}

impl OpenFoamDiffusion {
    fn command(&self, program: &str, case: &Path) -> ExternalCommand {
        ExternalCommand::new(program, case, case.join(format!("log.{program}")))
            .envs(tools::openfoam_env())
            .timeout(self.timeout)
    }

    /// τ_f of the pore space of `grid` along `axis`, the case written into `workdir` (kept,
    /// with its logs, so it can be rerun by hand with `./Allrun`).
    pub fn tortuosity_factor(
        &self,
        grid: &VoxelGrid,
        axis: Axis,
        workdir: &Path,
    ) -> Result<OpenFoamDiffusionInfo> {
        if tools::openfoam_dir().is_none() {
            return Err(Error::ToolMissing {
                tool: "OpenFOAM (laplacianFoam)".into(),
                hint: tools::INSTALL_HINT.into(),
            });
        }
        let start = Instant::now();
        let case = write_diffusion_case(workdir, grid, axis, self)?;
        if case.mesh.cells.is_empty() {
            // Nothing percolates: no mesh to solve on, and no flux.
            return Ok(OpenFoamDiffusionInfo {
                tau_factor: f64::INFINITY,
                porosity: case.porosity,
                inlet_flux: 0.0,
                outlet_flux: 0.0,
                cells: 0,
                iterations: 0,
                final_residual: 0.0,
                wall_s: start.elapsed().as_secs_f64(),
            });
        }
        let check = self.command("checkMesh", &case.dir);
        let out = run(&check, &mut |_| {})?;
        let text = std::fs::read_to_string(&out.log).map_err(|e| Error::io(&out.log, e))?;
        if !text.contains("Mesh OK.") {
            return Err(Error::Solver {
                command: check.display(),
                status: "checkMesh did not report 'Mesh OK.'".into(),
                log: out.log.clone(),
                tail: out.tail.join("\n"),
            });
        }
        let mut log = LaplacianFoamLog::default();
        let sim = self.command("laplacianFoam", &case.dir);
        let out = run(&sim, &mut |l| log.line(l))?;
        let fail = |status: String| Error::Solver {
            command: sim.display(),
            status,
            log: out.log.clone(),
            tail: out.tail.join("\n"),
        };
        match log.final_residual {
            Some(r) if r.is_finite() && r <= self.tolerance => {}
            Some(r) => {
                return Err(fail(format!(
                    "T did not converge to {:e} in {} PCG iterations (final residual {r:e})",
                    self.tolerance, log.iterations
                )))
            }
            None => return Err(fail("no 'Solving for T' line in the log".into())),
        }
        let mut info = tortuosity_from_case(&case, &log)?;
        info.wall_s = start.elapsed().as_secs_f64();
        Ok(info)
    }
}

/// [`OpenFoamDiffusion::tortuosity_factor`] with the default settings.
pub fn tortuosity_factor_openfoam(
    grid: &VoxelGrid,
    axis: Axis,
    workdir: &Path,
) -> Result<OpenFoamDiffusionInfo> {
    OpenFoamDiffusion::default().tortuosity_factor(grid, axis, workdir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_laplacianfoam_log() {
        let text = "\
|  \\\\    /   O peration     | Version:  v1912                                 |
Time = 1

DICPCG:  Solving for T, Initial residual = 1, Final residual = 8.5e-13, No Iterations 287
";
        let mut l = LaplacianFoamLog::default();
        for line in text.lines() {
            l.line(line);
        }
        assert_eq!(l.iterations, 287);
        assert_eq!(l.final_residual, Some(8.5e-13));
        assert_eq!(l.version.as_deref(), Some("v1912"));
    }
}
