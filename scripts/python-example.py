#!/usr/bin/env python3
"""The worked example of docs/python.md: a PoreSpy-style random image, calsim.transport on it,
and calsim's diffusive tortuosity factor beside TauFactor's on the same array.

usage: python scripts/python-example.py [N]        (N³ voxels, default 100)

Needs the calsim package (`pip install ./python`) and numpy; TauFactor (PyPI `taufactor`, which
pulls a multi-GB torch) only for the comparison: without it calsim's numbers alone are printed.
"""
import sys
import time

import numpy as np

import calsim

# %% 1. An image: overlapping spheres at random centres (porespy.generators.overlapping_spheres),
# periodic, radius 5 voxels, porosity 0.5; True = solid, array axis 0 = x.
n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
shape, radius, porosity = np.array([n, n, n]), 5.0, 0.5
rng = np.random.default_rng(42)
count = int(round(-np.log(porosity) * shape.prod() / (4 / 3 * np.pi * radius**3)))
axes = [np.arange(s) + 0.5 for s in shape]
solid = np.zeros(tuple(shape), dtype=bool)
r = int(np.ceil(radius))
for centre in rng.uniform(0, 1, (count, 3)) * shape:
    # Each sphere touches only the voxels of its bounding box (periodic wrap).
    idx = [np.arange(int(c) - r - 1, int(c) + r + 2) % s for c, s in zip(centre, shape)]
    d2 = sum(
        np.minimum(np.abs(a[i] - c), s - np.abs(a[i] - c)).reshape(sh) ** 2
        for a, i, c, s, sh in zip(axes, idx, centre, shape, [(-1, 1, 1), (1, -1, 1), (1, 1, -1)])
    )
    solid[np.ix_(*idx)] |= d2 <= radius**2
print(f"image {n}^3, {count} spheres of radius {radius:g} voxels, porosity {1 - solid.mean():.4f}")

# %% 2. Transport properties, as `calsim transport --json` gives them (voxel 1 µm).
t0 = time.time()
report = calsim.transport(solid, voxel_size=1e-6, axes="xyz")
print(f"calsim.transport: {time.time() - t0:.1f} s for x, y, z")
for axis, d in report["directions"].items():
    print(
        f"  {axis}: K = {d['permeability_m2']:.4e} m², tau streamline {d['tortuosity_streamline']:.4f}, "
        f"hydraulic {d['tortuosity_hydraulic']:.4f}, tau_f {d['tortuosity_factor']:.5f}"
    )

# %% 3. τ_f in TauFactor's convention, beside TauFactor on the same array. TauFactor takes
# 1 = conducting phase and solves along array axis 0, so the pore mask goes in, transposed
# for y and z.
try:
    import taufactor
except ImportError:
    taufactor = None
for name, order in (("x", (0, 1, 2)), ("y", (1, 0, 2)), ("z", (2, 1, 0))):
    t0 = time.time()
    ours = calsim.tortuosity_factor(solid, name)
    line = f"  {name}: calsim tau_f {ours['tau']:.5f}, D_eff {ours['D_eff']:.5f} ({time.time() - t0:.1f} s)"
    if taufactor is not None:
        pore = np.ascontiguousarray(np.transpose(~solid, order)).astype(np.float32)
        t0 = time.time()
        s = taufactor.Solver(pore, device="cpu")
        s.solve(verbose=False)
        tau = float(np.asarray(s.tau).ravel()[0])
        d_eff = float(np.asarray(s.D_eff).ravel()[0])
        line += (
            f"; TauFactor tau {tau:.5f}, D_eff {d_eff:.5f} ({time.time() - t0:.1f} s); "
            f"calsim/TauFactor - 1 = {ours['tau'] / tau - 1:+.2e}"
        )
    print(line)
if taufactor is None:
    print("TauFactor not installed (pip install taufactor): calsim's numbers only")
