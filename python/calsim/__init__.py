"""calsim from Python: transport properties of 3D pore images with calsim's native solvers.

- ``transport(image, voxel_size, ...)``: what ``calsim transport IMAGE --json`` computes
  (porosity, and per direction the connected porosity, Darcy permeability, streamline,
  hydraulic and diffusive tortuosity, ε/τ), as the same dict with the same names.
- ``tortuosity_factor(image, axis)``: only the diffusive tortuosity factor τ_f, TauFactor's
  convention (fixed concentrations on planes just outside the image, no-flux sides, ε the
  pore fraction of the whole image): ``{"tau", "D_eff", "porosity", ...}``.
- ``read_results(run_dir)``: the table ``calsim collect`` writes, as a pandas DataFrame when
  pandas is installed, else a dict of columns.

Images are 3D NumPy arrays (bool, integer or float; C or Fortran order), array axis 0 = x,
1 = y, 2 = z, nonzero voxels solid unless ``invert=True`` (the CLI's conventions). Bad arrays
(not 3D, NaN voxels, all solid, all pore) raise ``ValueError`` with the CLI's messages. The
solves release the GIL; Ctrl-C stops a running solve and raises ``KeyboardInterrupt``.
"""

import csv
import json
import os
from pathlib import Path

import numpy as np

from . import _native

__all__ = ["transport", "tortuosity_factor", "read_results", "__version__"]
__version__ = _native.CALSIM_VERSION


def _as_image(image):
    """A NumPy array of an element type the native side reads, without copying when it is one."""
    arr = np.asarray(image)
    if arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    elif arr.dtype.kind not in "biuf":
        raise TypeError(
            f"image must be a NumPy array of bool, integers or floats, not {arr.dtype}"
        )
    # Non-native byte order (e.g. '>f8' from a file) as native: the values are what count.
    if not arr.dtype.isnative:
        arr = arr.astype(arr.dtype.newbyteorder("="))
    return arr


def _axes(axes):
    """ "xyz", "x,y", ["x", "z"] -> ["x", "y", "z"] ..."""
    if isinstance(axes, str):
        return [a for a in axes.replace(",", "").replace(" ", "")]
    return [str(a) for a in axes]


def _threads(threads):
    if threads is None:
        return os.cpu_count() or 1
    if int(threads) < 1:
        raise ValueError(f"threads = {threads}: must be at least 1")
    return int(threads)


def transport(
    image,
    voxel_size,
    axes="xyz",
    boundary="periodic",
    invert=False,
    viscosity=3.2e-3,
    density=1300.0,
    threads=None,
    max_memory=None,
    flow="native",
    workdir=None,
    progress=None,
):
    """Transport properties of a 3D image, as ``calsim transport IMAGE --json`` gives them.

    image: 3D array, axis 0 = x; nonzero = solid (``invert=True``: nonzero = pore).
    voxel_size: voxel edge length in metres (e.g. 1e-6).
    axes: directions to solve, e.g. "xyz", "x", ["x", "z"].
    boundary: "periodic" (body-force drive) or "inlet-outlet" (reservoirs at both ends).
    viscosity, density: the fluid (Pa·s, kg/m³; the CLI's defaults).
    threads: threads per solve (default: every core); results do not depend on it.
    max_memory: refuse, with ``ValueError`` and the estimate, an image whose native solve is
        estimated to need more bytes than this (default: the memory available now).
    flow: "native" or "openfoam" (needs OpenFOAM; ``workdir`` then keeps its cases).
    progress: optional callable, called with a short text at each step.

    Returns the CLI's JSON report as a dict: ``shape``, ``voxel_size_m``, ``porosity`` and
    ``directions[axis]`` with ``permeability_m2``, ``tortuosity_streamline``,
    ``tortuosity_hydraulic``, ``tortuosity_factor``, ``connected_porosity``, ... .
    """
    text = _native.transport(
        _as_image(image),
        float(voxel_size),
        _axes(axes),
        str(boundary),
        bool(invert),
        float(viscosity),
        float(density),
        _threads(threads),
        None if max_memory is None else int(max_memory),
        str(flow),
        None if workdir is None else os.fspath(workdir),
        progress,
    )
    return json.loads(text)


def tortuosity_factor(image, axis, invert=False, threads=None, progress=None):
    """The diffusive tortuosity factor τ_f of the pore phase along ``axis`` ("x", "y", "z" or
    0, 1, 2), TauFactor's convention: D_eff = D ε / τ_f, fixed concentrations on planes just
    outside the image, no-flux sides, ε the pore fraction of the whole image.

    The same array convention as ``transport`` (nonzero = solid). TauFactor's ``Solver(img)``
    takes 1 = conducting phase and solves along axis 0: ``tortuosity_factor(solid, "x")``
    compares with ``taufactor.Solver((solid == 0).astype(float))``.

    Returns ``{"tau", "D_eff", "porosity", "iterations", "converged", "residual"}`` with
    ``D_eff`` = ε/τ_f relative to the free diffusivity (TauFactor's ``D_eff``); τ_f is
    ``inf`` (and D_eff 0) when no pore path joins the two ends.
    """
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        if not 0 <= int(axis) <= 2:
            raise ValueError(f"axis {axis} is not 0, 1 or 2 (x, y, z)")
        axis = "xyz"[int(axis)]
    tau, porosity, iterations, converged, residual = _native.tortuosity_factor(
        _as_image(image), str(axis), bool(invert), _threads(threads), progress
    )
    return {
        "tau": tau,
        "D_eff": porosity / tau if tau > 0 else 0.0,
        "porosity": porosity,
        "iterations": iterations,
        "converged": converged,
        "residual": residual,
    }


def _number(text):
    """A CSV cell as calsim writes it: int, float, empty (None) or text."""
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def read_results(run_dir, table="results"):
    """A table that ``calsim collect`` wrote: ``table`` = "results" (one row per case, degree
    and direction) or "cell" (the cell model's), read from ``run_dir/results/`` or from a
    ``collect -o`` directory itself.

    Returns a pandas DataFrame when pandas is installed, else a dict of columns (lists, numbers
    parsed, empty cells None).
    """
    run_dir = Path(run_dir)
    name = f"{table}.csv"
    candidates = [run_dir / "results" / name, run_dir / name]
    path = next((p for p in candidates if p.is_file()), None)
    if path is None:
        raise FileNotFoundError(
            f"{run_dir}: no {name} in it or in its results/ folder; "
            f"run `calsim collect {run_dir}` first"
        )
    try:
        import pandas
    except ImportError:
        pandas = None
    if pandas is not None:
        return pandas.read_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    return {h: [_number(r[i]) if i < len(r) else None for r in body] for i, h in enumerate(header)}
