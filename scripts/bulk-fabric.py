#!/usr/bin/env python3
"""Direction of the pore-solid interface inside the bulk region of each packing.

Usage: scripts/bulk-fabric.py DIR [DIR ...]
       scripts/bulk-fabric.py --control


DIR is a run directory or a study directory (its r01, r02, ... members are read). For every
`pore/<degree>/solid.npy` with its `pore.json` (the bulk region's z layers), counts the
pore-solid interfaces crossed per unit length along x, y and z inside the bulk region: the
stereological P_L of each direction (Underwood, Quantitative Stereology, 1970: for an
isotropic structure P_L = S_V / 2 along every line, so equal P_L in x, y and z). A structure
whose interfaces face the z direction less (pores and contacts drawn out along z) crosses
fewer interfaces along z: `pl_z_over_xy` < 1. The mean pore chord along a direction is
2 ε / P_L (every pore chord has two ends).

x and y are periodic (the bed's sides); along z only neighbour pairs inside the region count,
so neither plate nor the loose layers beside them enter. The voxel lattice treats x, y and z
alike, so a voxelised isotropic medium gives a ratio of 1 up to sampling.

`--control` measures the same ratio on five isotropic media instead: overlapping spheres of
16 voxels diameter placed uniformly in a periodic 96³ box (a Boolean model, porosity about
0.35), which tells how far from 1 sampling alone puts the ratio.

Prints one row per member and degree, then the mean and 95 % Student-t interval over members
of each degree's ratio. Needs NumPy and SciPy (the venv `scripts/install-solvers.sh` makes has
both).
"""

import json
import sys
from pathlib import Path

import numpy as np
from scipy import stats


def members(path):
    path = Path(path)
    if (path / "pore").is_dir():
        return [path]
    found = sorted(p for p in path.iterdir() if (p / "pore").is_dir())
    if not found:
        sys.exit(f"{path}: neither a run directory (no pore/) nor a study of run directories")
    return found


def interface_density(solid, axis, periodic):
    """Pore-solid interfaces per voxel length along `axis`."""
    if periodic:
        crossings = np.count_nonzero(solid != np.roll(solid, -1, axis=axis))
        length = solid.size
    else:
        a = np.take(solid, range(solid.shape[axis] - 1), axis=axis)
        b = np.take(solid, range(1, solid.shape[axis]), axis=axis)
        crossings = np.count_nonzero(a != b)
        length = a.size
    return crossings / length


def measure(pore_dir):
    info = json.loads((pore_dir / "pore.json").read_text())
    bulk = info.get("bulk")
    if not bulk or bulk.get("too_thin"):
        return None
    lo, hi = bulk["z_layers"]
    solid = np.load(pore_dir / "solid.npy").astype(bool)[:, :, lo:hi]
    eps = 1.0 - solid.mean()
    h = info["voxel_size_m"]
    pl = [
        interface_density(solid, 0, True),
        interface_density(solid, 1, True),
        interface_density(solid, 2, False),
    ]
    return {
        "degree_pct": info["degree_pct"],
        "porosity_bulk": eps,
        "pl_per_um": [p / (h * 1e6) for p in pl],
        "pore_chord_um": [2.0 * eps / p * h * 1e6 for p in pl],
        "pl_z_over_xy": pl[2] / (0.5 * (pl[0] + pl[1])),
        "pl_y_over_x": pl[1] / pl[0],
    }


def boolean_medium(n, d, porosity, seed):
    """Overlapping spheres of diameter d voxels, uniform in a periodic n³ box."""
    rng = np.random.default_rng(seed)
    count = int(round(np.log(1.0 / porosity) * n**3 / (np.pi / 6.0 * d**3)))
    r = d / 2.0
    solid = np.zeros((n, n, n), bool)
    span = int(np.ceil(r)) + 1
    offsets = np.arange(-span, span + 1)
    for c in rng.random((count, 3)) * n:
        # Voxel centres within the sphere's bounding box, wrapped periodically.
        idx = [np.floor(c[a]).astype(int) + offsets for a in range(3)]
        dist = [(i + 0.5 - c[a]) ** 2 for a, i in enumerate(idx)]
        inside = dist[0][:, None, None] + dist[1][None, :, None] + dist[2][None, None, :] < r * r
        ix, iy, iz = np.ix_(*(i % n for i in idx))
        solid[ix, iy, iz] |= inside
    return solid


def control():
    print("seed,porosity,pl_y_over_x,pl_z_over_xy")
    ratios = []
    for seed in range(1, 6):
        solid = boolean_medium(96, 16.0, 0.35, seed)
        pl = [interface_density(solid, a, True) for a in range(3)]
        ratios.append(pl[2] / (0.5 * (pl[0] + pl[1])))
        print(f"{seed},{1.0 - solid.mean():.4f},{pl[1] / pl[0]:.4f},{ratios[-1]:.4f}")
    v = np.array(ratios)
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v))
    print(f"pl_z_over_xy mean {v.mean():.4f} ± {half:.4f} (95 %), sd {v.std(ddof=1):.4f}")


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    if argv[1] == "--control":
        control()
        return
    rows = []
    print("member,degree_pct,porosity_bulk,chord_x_um,chord_y_um,chord_z_um,pl_y_over_x,pl_z_over_xy")
    for arg in argv[1:]:
        for m in members(arg):
            degrees = sorted((m / "pore").iterdir(), key=lambda p: float(p.name))
            for d in degrees:
                r = measure(d)
                if r is None:
                    continue
                rows.append(r)
                c = r["pore_chord_um"]
                print(
                    f"{m.name},{r['degree_pct']:g},{r['porosity_bulk']:.4f},"
                    f"{c[0]:.3f},{c[1]:.3f},{c[2]:.3f},{r['pl_y_over_x']:.4f},{r['pl_z_over_xy']:.4f}"
                )
    print()
    print("degree_pct,n,pl_y_over_x_mean,pl_y_over_x_ci95,pl_z_over_xy_mean,pl_z_over_xy_ci95")
    for deg in sorted({r["degree_pct"] for r in rows}):
        group = [r for r in rows if r["degree_pct"] == deg]
        n = len(group)
        out = [f"{deg:g}", str(n)]
        for key in ["pl_y_over_x", "pl_z_over_xy"]:
            v = np.array([r[key] for r in group])
            half = stats.t.ppf(0.975, n - 1) * v.std(ddof=1) / np.sqrt(n) if n > 1 else float("nan")
            out += [f"{v.mean():.4f}", f"{half:.4f}"]
        print(",".join(out))


if __name__ == "__main__":
    main(sys.argv)
