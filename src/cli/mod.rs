//! Command-line definitions (clap derive) for every command of DESIGN.md.
//!
//! `main.rs` parses [`Cli`] and hands each command to [`crate::workflow::commands`];
//! engine flags override the case file, which overrides the presets.

pub mod commands;
pub mod study;
pub mod tables;
pub mod transport;

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// calsim: calendering of Li-ion cathodes — DEM compaction, pore-scale flow,
/// porosity, permeability and tortuosity per direction and calendering degree.
#[derive(Debug, Parser)]
#[command(name = "calsim", version, about, long_about = None, propagate_version = true)]
#[command(
    after_help = "Exit codes: 0 success; 1 a stage or solver failed; 2 bad usage or bad input; 3 a comparison found differences beyond tolerance."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// DEM engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DemEngineArg {
    /// The native Rust DEM (EEPA, binder bonds, clumps).
    Native,
    /// LIGGGHTS-PUBLIC 3.8 (EEPA via `edinburgh`; no bond model).
    Liggghts,
}

/// Flow engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FlowEngineArg {
    /// The native voxel Stokes solver.
    Native,
    /// OpenFOAM v1912 simpleFoam on a voxel mesh.
    Openfoam,
}

/// Cell-model engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CellEngineArg {
    /// No cell model.
    None,
    /// The native reduced model (SPMe + lumped thermal).
    Native,
    /// PyBaMM DFN + lumped thermal.
    Pybamm,
}

/// Stage names for `--stop-after`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, ValueEnum)]
pub enum StageArg {
    Dem,
    Pore,
    Flow,
    Cell,
}

/// Image element type for `.raw` input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DtypeArg {
    Bool,
    U8,
    I8,
    U16,
    F32,
    F64,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in cases (name, particles, one line each).
    Presets,

    /// Write DIR/case.toml from a preset, every key with its value and a comment.
    Init {
        /// Directory to write case.toml into (created if missing).
        dir: PathBuf,
        /// Preset to start from (`calsim presets` lists them).
        #[arg(long, default_value = "demo")]
        preset: String,
        /// Overwrite an existing DIR/case.toml.
        #[arg(long)]
        force: bool,
    },

    /// Validate a case, resolve its defaults and write the run directory
    /// (case.resolved.toml, plan.json, rendered external inputs).
    Prepare {
        /// The case file.
        case: PathBuf,
        /// Run directory (default: runs/<case name>).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// Re-prepare a directory that holds a different case (finished stages are discarded).
        #[arg(long)]
        force: bool,
        /// Write a study directory of N realisations (seeds seed, seed + 1, …), one run
        /// directory each (r01 … rNN). A study file (a `[study]` table) always gives a study.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        realisations: Option<u32>,
    },

    /// Run the stages of a prepared run directory (finished items are skipped).
    Run {
        /// One or more run directories.
        #[arg(required = true)]
        run_dirs: Vec<PathBuf>,
        /// DEM engine (overrides the case file).
        #[arg(long, value_enum)]
        dem: Option<DemEngineArg>,
        /// Flow engine (overrides the case file).
        #[arg(long, value_enum)]
        flow: Option<FlowEngineArg>,
        /// Cell-model engine (overrides the case file; default none).
        #[arg(long, value_enum)]
        cell: Option<CellEngineArg>,
        /// Independent items (degrees, directions; a study's members) run concurrently
        /// [default: 1 for a run directory, the cores for a study directory].
        #[arg(long, short = 'j', value_parser = parse_jobs)]
        jobs: Option<usize>,
        /// Stop after this stage.
        #[arg(long, value_enum)]
        stop_after: Option<StageArg>,
        /// Re-run every item, even finished ones.
        #[arg(long)]
        force: bool,
        /// No progress bars.
        #[arg(long, short = 'q')]
        quiet: bool,
        /// Where a study directory's items run.
        #[arg(long, value_enum, default_value = "local")]
        executor: ExecutorArg,
        /// Extra `sbatch` arguments for `--executor slurm`, e.g. "--qos=short".
        #[arg(long, allow_hyphen_values = true)]
        slurm_args: Option<String>,
    },

    /// Write RUNDIR/results/ (CSV, JSON, plots, VTK) from the finished stages;
    /// several run directories with -o overlay them in one set of figures.
    Collect {
        #[arg(required = true)]
        run_dirs: Vec<PathBuf>,
        /// Output directory for a multi-run collection.
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
    },

    /// Show per stage and degree: done / pending / failed (and why); for a study run with
    /// `--executor slurm`, also each item's job array task and its state in squeue.
    Status {
        run_dir: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },

    /// Check which external tools are installed (path and version).
    Doctor,

    /// Prepare, run and collect the built-in demo case with the native engines.
    Demo {
        /// Run directory (default: runs/demo).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// No progress bars.
        #[arg(long, short = 'q')]
        quiet: bool,
    },

    /// Transport properties (porosity, permeability, tortuosities) of any 3D image.
    Transport {
        /// .npy, .tif/.tiff stack, or .raw (with --shape and --dtype).
        image: PathBuf,
        /// Voxel edge length in metres (e.g. 1e-6).
        #[arg(long)]
        voxel_size: f64,
        /// Directions to solve, comma separated.
        #[arg(long, default_value = "x,y,z", value_delimiter = ',')]
        axes: Vec<String>,
        /// Flow engine.
        #[arg(long, value_enum, default_value = "native")]
        flow: FlowEngineArg,
        /// Treat nonzero voxels as pore instead of solid.
        #[arg(long)]
        invert: bool,
        /// Print the pinned JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Write pore mask, velocity and pressure as VTK image data into this directory.
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// Shape of a .raw image: NX,NY,NZ (axis 0 = x, C order).
        #[arg(long, value_delimiter = ',')]
        shape: Option<Vec<usize>>,
        /// Element type of a .raw image.
        #[arg(long, value_enum)]
        dtype: Option<DtypeArg>,
        /// Boundary condition in the flow direction.
        #[arg(long, value_enum, default_value = "periodic")]
        boundary: BoundaryArg,
        /// Fluid viscosity, Pa·s.
        #[arg(long, default_value_t = 3.2e-3)]
        viscosity: f64,
        /// Fluid density, kg/m³.
        #[arg(long, default_value_t = 1300.0)]
        density: f64,
        /// Working directory for external engines (default: a temporary directory).
        #[arg(long)]
        workdir: Option<PathBuf>,
        /// Threads / MPI ranks.
        #[arg(long, short = 'j', default_value_t = 2, value_parser = parse_jobs)]
        jobs: usize,
        /// Refuse an image whose native solve is estimated to need more memory than this
        /// (e.g. 16G, 500M; default: the memory available when the solve starts).
        #[arg(long, value_parser = transport::parse_size)]
        max_memory: Option<u64>,
    },

    /// Run whichever engine has not run yet on the same inputs and compare.
    Crossval {
        run_dir: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },

    /// Pack a run directory into a self-contained, hash-listed .tar.zst archive.
    Archive {
        run_dir: PathBuf,
        /// Archive file (default: <run dir name>.tar.zst beside the run directory).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// Include large field files (flow fields).
        #[arg(long)]
        with_fields: bool,
    },

    /// Check every hash in an archive; name any file that differs or is missing.
    Verify { archive: PathBuf },

    /// Unpack an archive, re-run every stage from its inputs, compare with its results.
    Reproduce {
        archive: PathBuf,
        /// Directory to unpack and re-run in.
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
    },
}

/// Executor of `calsim run` on a study directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExecutorArg {
    /// This machine: members concurrently up to `--jobs`, within its memory.
    Local,
    /// A Slurm cluster: one job array per stage with `afterok` dependencies.
    Slurm,
}

/// Boundary condition in the flow direction for `calsim transport`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BoundaryArg {
    Periodic,
    InletOutlet,
}

/// Largest `--jobs`: each job is a thread (or an MPI rank), and far more than the cores
/// only costs memory; a typo such as 100000 would otherwise start that many threads.
pub const MAX_JOBS: usize = 1024;

/// `--jobs` must be a positive count: 0 would mean "no worker", which is refused
/// with the fix instead of running serially without saying so; above [`MAX_JOBS`] too.
fn parse_jobs(s: &str) -> std::result::Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 (how many items or threads run at once)".into()),
        Ok(n) if n > MAX_JOBS => Err(format!(
            "{n} is more than {MAX_JOBS}; use at most the number of cores (`nproc`)"
        )),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("{s:?} is not a whole number of jobs (e.g. 2)")),
    }
}
