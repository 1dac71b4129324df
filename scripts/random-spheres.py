"""Random packing of overlapping spheres as a u8 .npy (1 = solid, axis 0 = x), the generator of
`tests/common/flow.rs::random_spheres` (same LCG, seed, radius N/20, periodic): with POROSITY
0.5 it writes the `flow_perf` images (rs128.npy, rs256.npy) voxel for voxel.

Run:  python scripts/random-spheres.py N POROSITY OUT.npy

Prints `porosity P unknowns U`: U counts what the Stokes solve holds per unknown
(`src/flow/memory.rs::solve_peak_bytes`, periodic drive): each pore cell and each of its faces
towards +x, +y, +z whose far cell is pore too.
"""

import sys

import numpy as np

MASK = (1 << 64) - 1


def random_spheres(n, r, porosity, seed):
    solid = np.zeros((n, n, n), dtype=bool)
    s = seed

    def nxt():
        nonlocal s
        s = (s * 6364136223846793005 + 1442695040888963407) & MASK
        return float(s >> 11) / float(1 << 53)

    target = int((1.0 - porosity) * n**3)
    ri = int(np.ceil(r))
    d = np.arange(-ri, ri + 1)
    count = 0
    while count < target:
        c = [nxt() * n, nxt() * n, nxt() * n]
        # Per axis the voxel indices p and (p + 0.5 - c)², summed in the order x, y, z.
        p = [int(np.floor(c[a])) + d for a in range(3)]
        q = [(p[a] + 0.5 - c[a]) ** 2 for a in range(3)]
        d2 = (q[0][:, None, None] + q[1][None, :, None]) + q[2][None, None, :]
        inside = d2 <= r * r
        w = [np.mod(p[a], n) for a in range(3)]
        block = solid[np.ix_(w[0], w[1], w[2])]
        new = inside & ~block
        count += int(new.sum())
        solid[np.ix_(w[0], w[1], w[2])] = block | inside
    return solid


def main():
    n, porosity, out = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
    solid = random_spheres(n, n / 20.0, porosity, 42)
    np.save(out, solid.astype(np.uint8))
    pore = ~solid
    unknowns = int(pore.sum()) + sum(
        int((pore & np.roll(pore, -1, axis=a)).sum()) for a in range(3)
    )
    print(f"porosity {pore.mean():.5f} unknowns {unknowns}")


if __name__ == "__main__":
    main()
