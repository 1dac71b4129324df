//! [`OpenFoamSolver`]: the OpenFOAM implementation of [`FlowSolver`].
//!
//! One solve: write the case ([`super::case::write_case`]) into
//! `request.workdir/openfoam` (a temporary directory, removed afterwards, when
//! there is no workdir), run `checkMesh` and require `Mesh OK.` (it exits 0 even
//! when checks fail), run `simpleFoam` (or `decomposePar`, `mpirun -np N
//! simpleFoam -parallel`, `reconstructPar -latestTime`), then read `phi` and `p`
//! from the latest time directory. Face velocities are `phi / A` with the sign
//! of each mesh face relative to +axis; cell pressures are `p·ρ` (OpenFOAM's p
//! is kinematic). Every command runs through [`crate::engine::runner::run`] with
//! [`crate::engine::tools::openfoam_env`]. Logs go to `log.<app>` in the case,
//! or to `log_dir/flow-<deg>-<dir>-<app>.log` when the request names a log dir
//! (`<deg>/<dir>` = the last two components of the workdir).

use super::case::{write_case, CaseParams, PreparedCase};
use super::log::SimpleFoamLog;
use crate::engine::runner::{run, ExternalCommand};
use crate::engine::tools;
use crate::io::openfoam::field::{latest_time_dir, read_field, FoamField};
use crate::model::{BoundaryKind, FlowBoundary, FlowField, FlowRequest, FlowSolveInfo, FlowSolver};
use crate::{Error, Result};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Settings of the OpenFOAM engine.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenFoamSolver {
    /// SIMPLE iterations before giving up.
    pub max_iterations: usize,
    /// residualControl for p and U (measured to give < 3 % on Zick & Homsy at 1e-6).
    pub residual: f64,
    /// Wall-clock limit per command.
    pub timeout: Duration,
    /// Run in parallel only above this many fluid cells.
    pub parallel_min_cells: usize,
    /// Binary time-directory output (faster for large meshes).
    pub binary: bool,
    /// Under-relaxation factor of the U equation (SIMPLEC).
    pub u_relaxation: f64,
    /// No convergence within `max_iterations` is an error (else reported as data).
    pub fail_on_no_convergence: bool,
}

impl Default for OpenFoamSolver {
    fn default() -> Self {
        OpenFoamSolver {
            max_iterations: 20_000,
            residual: 1e-6,
            timeout: Duration::from_secs(6 * 3600),
            parallel_min_cells: 20_000,
            binary: true,
            u_relaxation: 0.9,
            fail_on_no_convergence: true,
        }
    }
}

static SCRATCH: AtomicUsize = AtomicUsize::new(0);

impl OpenFoamSolver {
    fn command(&self, program: &str, case: &Path, log: PathBuf) -> ExternalCommand {
        ExternalCommand::new(program, case, log)
            .envs(tools::openfoam_env())
            .timeout(self.timeout)
    }

    /// `log_dir/flow-<a>-<b>-<app>.log` with `<a>/<b>` the last two components of
    /// the workdir (`<deg>/<dir>` in a run directory), else `CASE/log.<app>`.
    fn log_path(request: &FlowRequest<'_>, case: &Path, app: &str) -> PathBuf {
        match (&request.log_dir, &request.workdir) {
            (Some(d), Some(w)) => {
                let parts: Vec<String> = w
                    .components()
                    .rev()
                    .take(2)
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                let item: Vec<&str> = parts.iter().rev().map(String::as_str).collect();
                d.join(format!("flow-{}-{app}.log", item.join("-")))
            }
            _ => case.join(format!("log.{app}")),
        }
    }

    /// Run a prepared case: checkMesh, then simpleFoam (serial or parallel).
    pub fn run_case(
        &self,
        request: &FlowRequest<'_>,
        case: &PreparedCase,
    ) -> Result<(SimpleFoamLog, f64)> {
        let dir = &case.dir;
        let check = self.command("checkMesh", dir, Self::log_path(request, dir, "checkMesh"));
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
        let mut parsed = SimpleFoamLog::default();
        let start = Instant::now();
        let ranks = case.ranks;
        let result = if ranks > 1 {
            let dec = self
                .command(
                    "decomposePar",
                    dir,
                    Self::log_path(request, dir, "decomposePar"),
                )
                .args(["-force"]);
            run(&dec, &mut |_| {})?;
            let mpirun = tools::which("mpirun").ok_or_else(|| Error::ToolMissing {
                tool: "mpirun".into(),
                hint: "install openmpi-bin, or run with one thread".into(),
            })?;
            let sim = self
                .command(
                    &mpirun.to_string_lossy(),
                    dir,
                    Self::log_path(request, dir, "simpleFoam"),
                )
                .args(["-np".to_string(), ranks.to_string()])
                .args([
                    "--allow-run-as-root",
                    "--oversubscribe",
                    "simpleFoam",
                    "-parallel",
                ]);
            let r = run(&sim, &mut |l| parsed.line(l));
            if r.is_ok() {
                let rec = self
                    .command(
                        "reconstructPar",
                        dir,
                        Self::log_path(request, dir, "reconstructPar"),
                    )
                    .args(["-latestTime"]);
                run(&rec, &mut |_| {})?;
            }
            r.map(|o| (o, sim))
        } else {
            let sim = self.command(
                "simpleFoam",
                dir,
                Self::log_path(request, dir, "simpleFoam"),
            );
            run(&sim, &mut |l| parsed.line(l)).map(|o| (o, sim))
        };
        let (out, sim) = result?;
        parsed.finish();
        let wall = start.elapsed().as_secs_f64();
        let fail = |status: String| Error::Solver {
            command: sim.display(),
            status,
            log: out.log.clone(),
            tail: out.tail.join("\n"),
        };
        if parsed.diverged {
            return Err(fail(
                "diverged (NaN residual or floating-point exception)".into(),
            ));
        }
        if !parsed.converged && self.fail_on_no_convergence {
            return Err(fail(format!(
                "did not converge to residual {:e} within {} iterations (last residual {:e})",
                self.residual, self.max_iterations, parsed.final_residual
            )));
        }
        Ok((parsed, wall))
    }
}

/// Convert the latest time directory of a finished case into a [`FlowField`].
///
/// `log` supplies the applied pressure gradient of a periodic drive.
pub fn field_from_case(
    case: &PreparedCase,
    params: &CaseParams,
    log: &SimpleFoamLog,
) -> Result<FlowField> {
    let time = latest_time_dir(&case.dir)?;
    let phi = read_field(&time.join("phi"))?;
    let p = read_field(&time.join("p"))?;
    let m = &case.mesh;
    let n_faces = m.faces.len();
    let n_int = m.n_internal();
    // Flux of every mesh face, internal then boundary patches in order.
    let mut flux = vec![0.0; n_faces];
    let internal = phi.internal.expand(n_int, 1);
    if internal.len() != n_int {
        return Err(bad(
            &time,
            "phi",
            format!(
                "{} internal values for {n_int} internal faces",
                internal.len()
            ),
        ));
    }
    flux[..n_int].copy_from_slice(&internal);
    for patch in &m.patches {
        if patch.size == 0 {
            continue;
        }
        let vals = patch_values(&phi, &patch.name, patch.size)
            .ok_or_else(|| bad(&time, "phi", format!("no values for patch {}", patch.name)))?;
        flux[patch.start..patch.start + patch.size].copy_from_slice(&vals);
    }
    let shape = case.shape;
    let area = m.voxel_size_m * m.voxel_size_m;
    let mut faces: [Vec<f64>; 3] = Default::default();
    for (b, f) in faces.iter_mut().enumerate() {
        let mut s = shape;
        s[b] += 1;
        *f = vec![0.0; s[0] * s[1] * s[2]];
    }
    for (q, site) in m.face_sites.iter().enumerate() {
        faces[site.axis as usize][site.mac] = f64::from(site.sign) * flux[q] / area;
    }
    let n_cells = m.cells.len();
    let pv = p.internal.expand(n_cells, 1);
    if pv.len() != n_cells {
        return Err(bad(
            &time,
            "p",
            format!("{} values for {n_cells} cells", pv.len()),
        ));
    }
    let mut pressure = vec![0.0; shape[0] * shape[1] * shape[2]];
    for (c, &v) in m.cells.iter().enumerate() {
        pressure[v] = pv[c] * params.density_kg_m3;
    }
    let a = params.direction.index();
    let h = m.voxel_size_m;
    let boundary = match params.boundary {
        BoundaryKind::Periodic => {
            let g = log.pressure_gradient.ok_or_else(|| {
                bad(
                    &case.dir,
                    "log.simpleFoam",
                    "no 'Pressure gradient source' line: was fvOptions read?".into(),
                )
            })?;
            FlowBoundary::Periodic {
                pressure_gradient_pa_m: g * params.density_kg_m3,
            }
        }
        BoundaryKind::InletOutlet => {
            let r = params.reservoir_voxels;
            let porous = shape[a] - 2 * r;
            let margin = (porous / 8).max(1).min(porous.saturating_sub(2) / 2);
            let (k1, k2) = (r + margin, r + porous - 1 - margin);
            let mean = |layer: usize| plane_mean(&pressure, &case.fluid, shape, a, layer);
            FlowBoundary::InletOutlet {
                inlet_velocity_m_s: case.drive_velocity_m_s,
                reservoir_voxels: r,
                pressure_drop_pa: mean(k1) - mean(k2),
                measured_length_m: (k2 - k1) as f64 * h,
            }
        }
    };
    Ok(FlowField {
        direction: params.direction,
        shape,
        voxel_size_m: h,
        viscosity_pa_s: params.viscosity_pa_s,
        periodic: case.periodic,
        fluid: case.fluid.clone(),
        face_velocity_m_s: faces,
        pressure_pa: pressure,
        boundary,
    })
}

/// Mean pressure over the fluid cells of one layer normal to `axis`.
fn plane_mean(p: &[f64], fluid: &[bool], shape: [usize; 3], axis: usize, layer: usize) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (v, (&pv, &f)) in p.iter().zip(fluid).enumerate() {
        let c = [
            v % shape[0],
            (v / shape[0]) % shape[1],
            v / (shape[0] * shape[1]),
        ];
        if f && c[axis] == layer {
            s += pv;
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

fn patch_values(f: &FoamField, name: &str, n: usize) -> Option<Vec<f64>> {
    f.patch_values(name, n).filter(|v| v.len() == n)
}

fn bad(dir: &Path, file: &str, msg: String) -> Error {
    Error::input(dir.join(file), msg)
}

impl FlowSolver for OpenFoamSolver {
    fn name(&self) -> &'static str {
        "openfoam"
    }

    fn solve(&self, request: &FlowRequest<'_>) -> Result<(FlowField, FlowSolveInfo)> {
        if tools::openfoam_dir().is_none() {
            return Err(Error::ToolMissing {
                tool: "OpenFOAM (simpleFoam)".into(),
                hint: tools::INSTALL_HINT.into(),
            });
        }
        let n_fluid = request.fluid.iter().filter(|f| **f).count();
        let ranks = if request.threads > 1
            && n_fluid >= self.parallel_min_cells
            && tools::which("mpirun").is_some()
        {
            request.threads
        } else {
            1
        };
        let params = CaseParams {
            direction: request.direction,
            boundary: request.boundary,
            reservoir_voxels: request.reservoir_voxels,
            viscosity_pa_s: request.viscosity_pa_s,
            density_kg_m3: request.density_kg_m3,
            reynolds: request.reynolds,
            max_iterations: self.max_iterations,
            residual: self.residual,
            u_relaxation: self.u_relaxation,
            ranks,
            binary: self.binary,
        };
        let (dir, scratch) = match &request.workdir {
            Some(w) => (w.join("openfoam"), false),
            None => {
                let n = SCRATCH.fetch_add(1, Ordering::Relaxed);
                let d = std::env::temp_dir()
                    .join(format!("calsim-openfoam-{}-{n}", std::process::id()));
                (d, true)
            }
        };
        let start = Instant::now();
        let result = (|| {
            let case = write_case(&dir, request.grid, request.fluid, &params)?;
            let (log, solve_wall) = self.run_case(request, &case)?;
            let field = field_from_case(&case, &params, &log)?;
            Ok((field, log, solve_wall, case.mesh.cells.len()))
        })();
        // A scratch case is removed after a success; after a failure it stays for
        // the log the error names.
        if scratch && result.is_ok() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        let (field, log, solve_wall, cells) = result?;
        let mut extra = serde_json::Map::new();
        if !scratch {
            extra.insert("case".into(), json!(dir));
        }
        extra.insert("ranks".into(), json!(ranks));
        extra.insert("simplefoam_wall_s".into(), json!(solve_wall));
        extra.insert(
            "settings".into(),
            json!(format!(
                "simpleFoam laminar, GAMG p relTol 0.1, smoothSolver U, consistent yes, U relaxation {}, residualControl {:e}",
                self.u_relaxation, self.residual
            )),
        );
        if let Some(g) = log.pressure_gradient {
            extra.insert("pressure_gradient_kinematic_m_s2".into(), json!(g));
        }
        let info = FlowSolveInfo {
            solver: "openfoam".into(),
            cells,
            iterations: log.iterations,
            converged: log.converged,
            final_residual: log.final_residual,
            wall_s: start.elapsed().as_secs_f64(),
            version: format!("OpenFOAM {}", log.version.as_deref().unwrap_or("v1912")),
            extra,
        };
        Ok((field, info))
    }
}
