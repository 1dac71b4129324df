//! `calsim transport IMAGE`: transport properties of any 3D image.
//!
//! - [`transport`]: the command (read the image, solve, VTK output).
//! - [`transport_grid`]: the analysis of an image already in memory, which the command and the
//!   Python bindings share, with [`TransportSettings`] and the [`Step`]s it reports.
//! - [`parse_size`]: the `--max-memory` value.

use crate::case::FlowEngine;
use crate::flow::{NativeStokes, StokesParams};
use crate::io::image::{read_image, ImageOptions};
use crate::metrics::transport::{
    percolating_masks, transport_direction_on, FactorFn, TransportOptions,
};
use crate::model::{
    Axis, BoundaryKind, DirectionTransport, FlowField, FlowSolver, TransportReport, VoxelGrid,
};
use crate::workflow::engines::{add_effective_transport, factor_fn, flow_solver};
use crate::workflow::progress::StageBar;
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Parsed arguments of `calsim transport`.
#[derive(Debug, Clone)]
pub struct TransportArgs {
    pub image: PathBuf,
    pub voxel_size: f64,
    pub axes: Vec<String>,
    pub flow: FlowEngine,
    pub invert: bool,
    pub vtk: Option<PathBuf>,
    pub shape: Option<Vec<usize>>,
    pub dtype: Option<String>,
    pub boundary: BoundaryKind,
    pub viscosity: f64,
    pub density: f64,
    pub workdir: Option<PathBuf>,
    pub jobs: usize,
    /// Refuse an image whose estimated solve memory exceeds this many bytes (`None`: the
    /// memory available now, where the system says).
    pub max_memory: Option<u64>,
}

impl TransportArgs {
    /// Everything but how to read the image and where to write VTK.
    pub fn settings(&self) -> TransportSettings {
        TransportSettings {
            voxel_size: self.voxel_size,
            axes: self.axes.clone(),
            flow: self.flow,
            boundary: self.boundary,
            viscosity: self.viscosity,
            density: self.density,
            workdir: self.workdir.clone(),
            jobs: self.jobs,
            max_memory: self.max_memory,
        }
    }
}

/// How to analyse an image already in memory ([`transport_grid`]), with the meaning and
/// checks of the `calsim transport` options of the same names.
#[derive(Debug, Clone)]
pub struct TransportSettings {
    pub voxel_size: f64,
    /// Directions to solve, "x", "y" or "z" (duplicates are solved once).
    pub axes: Vec<String>,
    pub flow: FlowEngine,
    pub boundary: BoundaryKind,
    pub viscosity: f64,
    pub density: f64,
    pub workdir: Option<PathBuf>,
    pub jobs: usize,
    /// See [`TransportArgs::max_memory`].
    pub max_memory: Option<u64>,
}

/// What [`transport_grid`] is doing, for a progress display (and VTK output).
pub enum Step<'a> {
    /// Finding the percolating pore space of every direction.
    Connectivity,
    /// Starting the flow, tortuosity and τ_f solves along an axis.
    Solving(Axis),
    /// One direction finished (`field`: None when nothing percolates).
    Done {
        axis: Axis,
        transport: &'a DirectionTransport,
        field: Option<&'a FlowField>,
    },
}

/// Run the transport analysis described by `args`.
pub fn transport(args: &TransportArgs) -> Result<TransportReport> {
    let settings = args.settings();
    // Bad options are refused before the image is read.
    check_settings(&settings)?;
    // Output paths before any work: a VTK directory that cannot be one would otherwise
    // fail only after the solves, losing their table.
    if let Some(dir) = &args.vtk {
        crate::io::output_path::check_dir("--vtk", dir)?;
        std::fs::create_dir_all(dir).map_err(|e| {
            Error::Usage(format!(
                "--vtk {}: cannot create the directory: {e}",
                dir.display()
            ))
        })?;
    }
    let raw_shape = match &args.shape {
        None => None,
        Some(v) if v.len() == 3 => Some([v[0], v[1], v[2]]),
        Some(v) => {
            return Err(Error::Usage(format!(
                "--shape needs three numbers NX,NY,NZ, got {v:?}"
            )))
        }
    };
    let opts = ImageOptions {
        invert: args.invert,
        raw_shape,
        raw_dtype: args.dtype.clone(),
    };
    let grid = read_image(&args.image, &opts)?;
    let vtk_mask: Option<Vec<u8>> = args
        .vtk
        .as_ref()
        .map(|_| grid.solid.iter().map(|s| *s as u8).collect());
    // One step per direction (a 256³ image takes over a minute each); on stderr, and only
    // when stderr is a terminal, so `--json` output and scripts are unaffected.
    let bar = StageBar::new(false, "transport", settings.axes.len() as u64);
    let mut on_step = |step: Step<'_>| -> Result<()> {
        match step {
            Step::Connectivity => bar.set_message("connectivity"),
            Step::Solving(axis) => bar.set_message(&format!("{axis}: flow, tortuosities, τ_f")),
            Step::Done { axis, field, .. } => {
                if let (Some(dir), Some(f)) = (&args.vtk, field) {
                    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
                    crate::io::vtk::write_flow_vti(f, &dir.join(format!("flow-{axis}.vti")))?;
                    crate::report::collect::write_field_streamlines(
                        f,
                        crate::report::collect::STREAMLINES_PER_FIELD,
                        &dir.join(format!("streamlines-{axis}.vtp")),
                    )?;
                }
                bar.inc(&format!("{axis} done"));
            }
        }
        Ok(())
    };
    let report = transport_grid(&args.image, grid, &settings, &mut on_step)?;
    bar.finish();
    if let (Some(dir), Some(vtk_mask)) = (&args.vtk, vtk_mask) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        crate::io::vtk::write_mask_vti(
            report.shape,
            report.voxel_size_m,
            [0.0; 3],
            "solid",
            vtk_mask,
            &dir.join("solid.vti"),
        )?;
    }
    Ok(report)
}

/// The option checks of [`transport_grid`], which [`transport`] makes before reading the file.
fn check_settings(settings: &TransportSettings) -> Result<Vec<Axis>> {
    if !(settings.voxel_size > 0.0 && settings.voxel_size.is_finite()) {
        return Err(Error::Usage(format!(
            "--voxel-size {} must be a positive length in metres (e.g. 1e-6)",
            settings.voxel_size
        )));
    }
    // Beyond these ranges the SI scaling of the solve over- or underflows and the results
    // would be NaN or 0 from a converged solve (crate::model::physical_range).
    use crate::model::physical_range::{DENSITY_KG_M3, VISCOSITY_PA_S, VOXEL_SIZE_M};
    for (option, v, range, hint) in [
        (
            "--voxel-size",
            settings.voxel_size,
            VOXEL_SIZE_M,
            "the voxel edge in metres, e.g. 1e-6 for 1 µm",
        ),
        (
            "--viscosity",
            settings.viscosity,
            VISCOSITY_PA_S,
            "the fluid's dynamic viscosity in Pa·s, e.g. 0.0032",
        ),
        (
            "--density",
            settings.density,
            DENSITY_KG_M3,
            "the fluid's density in kg/m³, e.g. 1300",
        ),
    ] {
        if !range.contains(v) {
            return Err(Error::Usage(format!(
                "{option} {v:e} is outside {}, where the flow solve's SI results stay finite: give {hint}",
                range.describe()
            )));
        }
    }
    let mut axes = Vec::new();
    for a in &settings.axes {
        let axis = Axis::parse(a)
            .ok_or_else(|| Error::Usage(format!("--axes: {a:?} is not x, y or z")))?;
        if !axes.contains(&axis) {
            axes.push(axis);
        }
    }
    Ok(axes)
}

/// Transport properties of `grid` (from [`read_image`] or
/// [`crate::io::image::grid_from_array`]; `source` names it in messages), as `calsim
/// transport` computes them: the same checks, solvers and report. `on_step` sees each step;
/// its error ends the analysis. A solve stopped with [`crate::flow::cancel::request`] ends it
/// with [`Error::Interrupted`].
pub fn transport_grid(
    source: &Path,
    mut grid: VoxelGrid,
    settings: &TransportSettings,
    on_step: &mut dyn FnMut(Step<'_>) -> Result<()>,
) -> Result<TransportReport> {
    let axes = check_settings(settings)?;
    grid.voxel_size_m = settings.voxel_size;
    if settings.flow == FlowEngine::Native {
        check_memory(source, &grid, &axes, settings)?;
    }
    if settings.flow == FlowEngine::Openfoam {
        check_openfoam_workdir(settings.workdir.as_deref())?;
    }
    let scratch;
    let workdir = match (&settings.workdir, settings.flow) {
        (Some(d), _) => Some(d.clone()),
        (None, FlowEngine::Openfoam) => {
            scratch = tempfile_dir()?;
            Some(scratch.clone())
        }
        (None, FlowEngine::Native) => None,
    };
    let topts = TransportOptions {
        axes: axes.clone(),
        boundary: [settings.boundary; 3],
        viscosity_pa_s: settings.viscosity,
        density_kg_m3: settings.density,
        workdir: workdir.clone(),
        // More threads than cores only slows the native solve and oversubscribes MPI.
        threads: settings.jobs.clamp(1, cores()),
        ..TransportOptions::default()
    };
    let solver: Box<dyn FlowSolver> = match settings.flow {
        // Periodic directions of one image share one native system: one setup, not three.
        FlowEngine::Native if axes.len() > 1 => {
            Box::new(NativeStokes::new(StokesParams::default()).keeping_system())
        }
        engine => flow_solver(engine),
    };
    let factor: FactorFn<'_> = &factor_fn;
    let mut directions = BTreeMap::new();
    let porosity = grid.porosity();
    on_step(Step::Connectivity)?;
    for (axis, fluid) in axes.into_iter().zip(percolating_masks(&grid, &topts)) {
        crate::flow::cancel::check()?;
        on_step(Step::Solving(axis))?;
        let mut o = topts.clone();
        if let Some(w) = &workdir {
            o.workdir = Some(w.join(axis.name()));
        }
        let (mut t, field) =
            transport_direction_on(&grid, &fluid, axis, &o, solver.as_ref(), Some(factor))?;
        add_effective_transport(&mut t, porosity);
        on_step(Step::Done {
            axis,
            transport: &t,
            field: field.as_ref(),
        })?;
        directions.insert(axis.name().to_string(), t);
    }
    Ok(TransportReport {
        shape: grid.shape,
        voxel_size_m: grid.voxel_size_m,
        porosity,
        directions,
    })
}

/// Refuse, before the solver allocates anything, an image whose native solve is estimated
/// ([`crate::flow::memory::solve_peak_bytes`]) to need more than `--max-memory` or, without
/// it, more than the memory available now.
fn check_memory(
    source: &Path,
    grid: &VoxelGrid,
    axes: &[Axis],
    settings: &TransportSettings,
) -> Result<()> {
    let (limit, what) = match settings.max_memory {
        Some(b) => (b, format!("--max-memory {}", format_bytes(b))),
        None => match crate::flow::memory::available_bytes() {
            Some(b) => (
                b,
                format!("the {} of memory available now", format_bytes(b)),
            ),
            None => return Ok(()),
        },
    };
    let reservoir = TransportOptions::default().reservoir_voxels;
    let need = axes
        .iter()
        .map(|&a| {
            let res = match settings.boundary {
                BoundaryKind::Periodic => 0,
                BoundaryKind::InletOutlet => reservoir,
            };
            crate::flow::memory::solve_peak_bytes(grid, a, res)
        })
        .max()
        .unwrap_or(0);
    if need <= limit {
        return Ok(());
    }
    let [nx, ny, nz] = grid.shape;
    Err(Error::input(
        source,
        format!(
            "the native flow solve of this {nx}x{ny}x{nz} image (porosity {:.3}) needs about {} \
             (estimate), more than {what}: crop or coarsen the image, or give --max-memory \
             if more memory will be free",
            grid.porosity(),
            format_bytes(need)
        ),
    ))
}

/// `3.39 GiB`, `512 MiB`.
fn format_bytes(b: u64) -> String {
    const MIB: f64 = 1024.0 * 1024.0;
    let b = b as f64;
    if b >= 1024.0 * MIB {
        format!("{:.2} GiB", b / (1024.0 * MIB))
    } else {
        format!("{:.0} MiB", b / MIB)
    }
}

/// A size as `--max-memory` takes it: bytes, or a number with K, M, G or T (powers of 1024,
/// an optional `iB` or `B` after the letter), e.g. `16G`, `16GiB`, `500M`.
pub fn parse_size(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let unit = unit.trim().to_ascii_lowercase();
    let scale: u64 = match unit.trim_end_matches("ib").trim_end_matches('b') {
        "" => 1,
        "k" => 1 << 10,
        "m" => 1 << 20,
        "g" => 1 << 30,
        "t" => 1 << 40,
        _ => {
            return Err(format!(
                "{s:?} is not a size: use e.g. 16G, 500M or a byte count"
            ))
        }
    };
    match num.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok((v * scale as f64) as u64),
        _ => Err(format!(
            "{s:?} is not a size: use e.g. 16G, 500M or a byte count"
        )),
    }
}

/// Cores available to this process (1 when unknown).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// OpenFOAM's tools cannot take a case path holding a space: refuse such a `--workdir` (or
/// scratch directory under the system's temporary directory) before any work.
fn check_openfoam_workdir(workdir: Option<&Path>) -> Result<()> {
    let (dir, fix) = match workdir {
        Some(d) => (d.to_path_buf(), "give --workdir a path without spaces"),
        None => (
            std::env::temp_dir(),
            "give --workdir a path without spaces (the default is under the temporary directory, TMPDIR)",
        ),
    };
    let absolute = std::path::absolute(&dir).unwrap_or(dir);
    if absolute.to_string_lossy().chars().any(char::is_whitespace) {
        return Err(Error::Usage(format!(
            "{}: the OpenFOAM case directory's path holds a space, which OpenFOAM's tools (checkMesh, simpleFoam) cannot take in a case path; {fix}",
            absolute.display()
        )));
    }
    Ok(())
}

/// A fresh scratch directory for external engines.
fn tempfile_dir() -> Result<PathBuf> {
    let base = std::env::temp_dir().join(format!("calsim-transport-{}", std::process::id()));
    std::fs::create_dir_all(&base).map_err(|e| Error::io(&base, e))?;
    Ok(base)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_take_binary_suffixes() {
        assert_eq!(parse_size("16G"), Ok(16 << 30));
        assert_eq!(parse_size("16GiB"), Ok(16 << 30));
        assert_eq!(parse_size("1.5g"), Ok(3 << 29));
        assert_eq!(parse_size("500M"), Ok(500 << 20));
        assert_eq!(parse_size("4096"), Ok(4096));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("0").is_err());
        assert!(parse_size("-1G").is_err());
    }

    #[test]
    fn sizes_print_in_mib_or_gib() {
        assert_eq!(format_bytes(512 << 20), "512 MiB");
        assert_eq!(format_bytes(3 << 30), "3.00 GiB");
    }
}
