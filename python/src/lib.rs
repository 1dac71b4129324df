//! `calsim._native`: the compiled half of the `calsim` Python package (the Python half,
//! `calsim/__init__.py`, is the public API and documents it).
//!
//! - [`transport`]: `calsim transport` on a NumPy array ([`calsim::cli::transport::transport_grid`]),
//!   returning the report as the CLI's `--json` text.
//! - [`tortuosity_factor`]: the native diffusion solve alone, TauFactor's convention.
//!
//! Arrays become a [`VoxelGrid`] through [`calsim::io::image::grid_from_array`], so bad arrays
//! get the CLI's messages (as `ValueError`). Solves run on a worker thread with the GIL
//! released; the calling thread polls the interpreter's signal handlers every 50 ms and, on
//! Ctrl-C (or an exception from the progress callback), asks the solve to stop
//! ([`calsim::flow::cancel`]), waits for it and raises.

use calsim::cli::transport::{transport_grid, Step, TransportSettings};
use calsim::model::{Axis, BoundaryKind, VoxelGrid};
use numpy::PyReadonlyArrayDyn;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// Large blocks on transparent huge pages, as in the `calsim` binary (the solvers' stencil
/// sweeps miss the TLB less).
#[global_allocator]
static ALLOCATOR: calsim::huge_pages::HugePageAllocator = calsim::huge_pages::HugePageAllocator;

/// How arrays are named in messages (the CLI names the file).
const SOURCE: &str = "array";

/// A calsim error as a Python exception: bad input or usage is a `ValueError` with the
/// CLI's message, an interrupted solve a `KeyboardInterrupt`, anything else a `RuntimeError`.
fn to_py(e: calsim::Error) -> PyErr {
    match e {
        calsim::Error::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(e.to_string()),
        e if e.exit_code() == 2 => PyValueError::new_err(e.to_string()),
        e => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The array as a grid (nonzero = solid unless `invert`), through the library's checks.
fn grid_of(image: &Bound<'_, PyAny>, invert: bool) -> PyResult<VoxelGrid> {
    let source = Path::new(SOURCE);
    macro_rules! try_element_types {
        ($($t:ty),*) => {$(
            if let Ok(a) = image.extract::<PyReadonlyArrayDyn<'_, $t>>() {
                return calsim::io::image::grid_from_array(source, a.as_array(), invert)
                    .map_err(to_py);
            }
        )*};
    }
    try_element_types!(bool, u8, i8, u16, i16, u32, i32, u64, i64, f32, f64);
    Err(PyTypeError::new_err(
        "image must be a NumPy array of bool, integers, float32 or float64",
    ))
}

/// Run `work` on a worker thread with the GIL released, forwarding its progress messages to
/// `progress` and turning Ctrl-C into a cancel of the running solve.
fn run_cancellable<T: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&dyn Fn(String)) -> calsim::Result<T> + Send,
) -> PyResult<T> {
    let (tx, rx) = mpsc::channel::<String>();
    let (result, raised) = py.detach(move || {
        std::thread::scope(|scope| {
            let worker = scope.spawn(move || {
                let send = move |m: String| {
                    // The receiver outlives the worker; a send cannot fail while it runs.
                    let _ = tx.send(m);
                };
                work(&send)
            });
            let mut raised: Option<PyErr> = None;
            loop {
                let message = match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(m) => Some(m),
                    Err(mpsc::RecvTimeoutError::Timeout) => None,
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                };
                if raised.is_some() {
                    continue;
                }
                let polled = Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    if let (Some(m), Some(cb)) = (message, &progress) {
                        cb.call1(py, (m,))?;
                    }
                    Ok(())
                });
                if let Err(e) = polled {
                    calsim::flow::cancel::request();
                    raised = Some(e);
                }
            }
            let result = worker.join();
            if raised.is_some() {
                calsim::flow::cancel::clear();
            }
            (result, raised)
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    match result {
        Ok(r) => r.map_err(to_py),
        Err(_) => Err(PyRuntimeError::new_err(
            "the calsim solve panicked (a bug: please report it with the array's shape)",
        )),
    }
}

fn parse_boundary(s: &str) -> PyResult<BoundaryKind> {
    match s {
        "periodic" => Ok(BoundaryKind::Periodic),
        "inlet-outlet" | "inlet_outlet" => Ok(BoundaryKind::InletOutlet),
        other => Err(PyValueError::new_err(format!(
            "boundary {other:?} is not \"periodic\" or \"inlet-outlet\""
        ))),
    }
}

fn parse_flow(s: &str) -> PyResult<calsim::case::FlowEngine> {
    match s {
        "native" => Ok(calsim::case::FlowEngine::Native),
        "openfoam" => Ok(calsim::case::FlowEngine::Openfoam),
        other => Err(PyValueError::new_err(format!(
            "flow {other:?} is not \"native\" or \"openfoam\""
        ))),
    }
}

/// `calsim transport` on an array: the report as the CLI's `--json` text.
#[pyfunction]
#[pyo3(signature = (image, voxel_size, axes, boundary, invert, viscosity, density, threads, max_memory, flow, workdir, progress))]
#[allow(clippy::too_many_arguments)]
fn transport(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    voxel_size: f64,
    axes: Vec<String>,
    boundary: &str,
    invert: bool,
    viscosity: f64,
    density: f64,
    threads: usize,
    max_memory: Option<u64>,
    flow: &str,
    workdir: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let settings = TransportSettings {
        voxel_size,
        axes,
        flow: parse_flow(flow)?,
        boundary: parse_boundary(boundary)?,
        viscosity,
        density,
        workdir,
        jobs: threads.max(1),
        max_memory,
    };
    let grid = grid_of(image, invert)?;
    let report = run_cancellable(py, progress, move |send| {
        let mut on_step = |step: Step<'_>| -> calsim::Result<()> {
            send(match step {
                Step::Connectivity => "connectivity".to_string(),
                Step::Solving(axis) => format!("{axis}: flow, tortuosities, tau_f"),
                Step::Done { axis, .. } => format!("{axis} done"),
            });
            Ok(())
        };
        transport_grid(Path::new(SOURCE), grid, &settings, &mut on_step)
    })?;
    serde_json::to_string(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// τ_f of the whole pore phase along `axis` (TauFactor's convention):
/// `(tau, porosity, iterations, converged, relative residual)`.
#[pyfunction]
#[pyo3(signature = (image, axis, invert, threads, progress))]
fn tortuosity_factor(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    axis: &str,
    invert: bool,
    threads: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<(f64, f64, usize, bool, f64)> {
    let axis = Axis::parse(axis)
        .ok_or_else(|| PyValueError::new_err(format!("axis {axis:?} is not x, y or z")))?;
    let grid = grid_of(image, invert)?;
    run_cancellable(py, progress, move |_| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .map_err(|e| calsim::Error::stage("flow", format!("thread pool: {e}")))?;
        pool.install(|| {
            let fluid: Vec<bool> = grid.solid.iter().map(|s| !s).collect();
            let params = calsim::flow::DiffusionParams::default();
            let info = calsim::flow::tortuosity_factor(&grid, &fluid, axis, &params)?;
            Ok((
                info.tau_factor,
                info.porosity,
                info.iterations,
                info.converged,
                info.residual,
            ))
        })
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(transport, m)?)?;
    m.add_function(wrap_pyfunction!(tortuosity_factor, m)?)?;
    m.add("CALSIM_VERSION", calsim::VERSION)?;
    Ok(())
}
