//! `calsim transport IMAGE`: transport properties of any 3D image.

use crate::case::FlowEngine;
use crate::flow::{NativeStokes, StokesParams};
use crate::io::image::{read_image, ImageOptions};
use crate::metrics::transport::{
    percolating_masks, transport_direction_on, FactorFn, TransportOptions,
};
use crate::model::{Axis, BoundaryKind, FlowSolver, TransportReport};
use crate::workflow::engines::{add_effective_transport, factor_fn, flow_solver};
use crate::workflow::progress::StageBar;
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::PathBuf;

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
}

/// Run the transport analysis described by `args`.
pub fn transport(args: &TransportArgs) -> Result<TransportReport> {
    if !(args.voxel_size > 0.0 && args.voxel_size.is_finite()) {
        return Err(Error::Usage(format!(
            "--voxel-size {} must be a positive length in metres (e.g. 1e-6)",
            args.voxel_size
        )));
    }
    let mut axes = Vec::new();
    for a in &args.axes {
        let axis = Axis::parse(a)
            .ok_or_else(|| Error::Usage(format!("--axes: {a:?} is not x, y or z")))?;
        if !axes.contains(&axis) {
            axes.push(axis);
        }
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
    let mut grid = read_image(&args.image, &opts)?;
    grid.voxel_size_m = args.voxel_size;
    let scratch;
    let workdir = match (&args.workdir, args.flow) {
        (Some(d), _) => Some(d.clone()),
        (None, FlowEngine::Openfoam) => {
            scratch = tempfile_dir()?;
            Some(scratch.clone())
        }
        (None, FlowEngine::Native) => None,
    };
    let topts = TransportOptions {
        axes: axes.clone(),
        boundary: [args.boundary; 3],
        viscosity_pa_s: args.viscosity,
        density_kg_m3: args.density,
        workdir: workdir.clone(),
        threads: args.jobs.max(1),
        ..TransportOptions::default()
    };
    let solver: Box<dyn FlowSolver> = match args.flow {
        // Periodic directions of one image share one native system: one setup, not three.
        FlowEngine::Native if axes.len() > 1 => {
            Box::new(NativeStokes::new(StokesParams::default()).keeping_system())
        }
        engine => flow_solver(engine),
    };
    let factor: FactorFn<'_> = &factor_fn;
    let mut directions = BTreeMap::new();
    let porosity = grid.porosity();
    // One step per direction (a 256³ image takes over a minute each); on stderr, and only
    // when stderr is a terminal, so `--json` output and scripts are unaffected.
    let bar = StageBar::new(false, "transport", axes.len() as u64);
    bar.set_message("connectivity");
    for (axis, fluid) in axes.into_iter().zip(percolating_masks(&grid, &topts)) {
        bar.set_message(&format!("{axis}: flow, tortuosities, τ_f"));
        let mut o = topts.clone();
        if let Some(w) = &workdir {
            o.workdir = Some(w.join(axis.name()));
        }
        let (mut t, field) =
            transport_direction_on(&grid, &fluid, axis, &o, solver.as_ref(), Some(factor))?;
        add_effective_transport(&mut t, porosity);
        if let Some(dir) = &args.vtk {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            if let Some(f) = &field {
                crate::io::vtk::write_flow_vti(f, &dir.join(format!("flow-{axis}.vti")))?;
                crate::io::vtk::write_field_streamlines(
                    f,
                    crate::report::collect::STREAMLINES_PER_FIELD,
                    &dir.join(format!("streamlines-{axis}.vtp")),
                )?;
            }
        }
        directions.insert(axis.name().to_string(), t);
        bar.inc(&format!("{axis} done"));
    }
    bar.finish();
    if let Some(dir) = &args.vtk {
        let mask: Vec<u8> = grid.solid.iter().map(|s| *s as u8).collect();
        crate::io::vtk::write_mask_vti(
            grid.shape,
            grid.voxel_size_m,
            grid.origin_m,
            "solid",
            mask,
            &dir.join("solid.vti"),
        )?;
    }
    Ok(TransportReport {
        shape: grid.shape,
        voxel_size_m: grid.voxel_size_m,
        porosity,
        directions,
    })
}

/// A fresh scratch directory for external engines.
fn tempfile_dir() -> Result<PathBuf> {
    let base = std::env::temp_dir().join(format!("calsim-transport-{}", std::process::id()));
    std::fs::create_dir_all(&base).map_err(|e| Error::io(&base, e))?;
    Ok(base)
}
