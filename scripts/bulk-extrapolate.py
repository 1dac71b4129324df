#!/usr/bin/env python3
"""Error of each resolution against the extrapolated bulk permeability (docs/bulk.md, "Resolution").

    scripts/bulk-extrapolate.py TABLE.md

TABLE.md is the output of scripts/bulk-convergence.sh (one row per wall treatment, voxels per
diameter and degree). Per wall treatment, degree and direction: the apparent order p from the
three finest resolutions (K(N) = K∞ − C N^−p solved for p by bisection), then Richardson from the
two finest, K∞ = K₃ + (K₃ − K₂)/((N₃/N₂)^p − 1); with no monotone trend (differences of
alternating sign) the finest value stands for K∞. Prints every resolution's error against K∞.
"""
import sys
from collections import defaultdict


def apparent_order(n, k):
    (n1, n2, n3), (k1, k2, k3) = n[-3:], k[-3:]
    if k2 == k1:
        return None
    r = (k3 - k2) / (k2 - k1)
    if not r > 0:
        return None
    f = lambda p: (n2 ** -p - n3 ** -p) / (n1 ** -p - n2 ** -p) - r
    lo, hi = 0.2, 8.0
    if f(lo) * f(hi) > 0:
        return None
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if f(lo) * f(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def main(path):
    series = defaultdict(list)
    for line in open(path, encoding="utf-8"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 7 or not cells[1].replace(".", "").isdigit():
            continue
        walls, n, degree = cells[0], float(cells[1]), cells[3]
        for axis, value in zip(("xx", "yy", "zz"), cells[4:7]):
            if value not in ("", "–"):
                series[(walls, degree, axis)].append((n, float(value)))
    for (walls, degree, axis), points in sorted(series.items()):
        points.sort()
        n = [p[0] for p in points]
        k = [p[1] for p in points]
        p = apparent_order(n, k) if len(n) >= 3 else None
        if p is None:
            k_inf, how = k[-1], "finest value (no monotone trend)"
        else:
            k_inf, how = k[-1] + (k[-1] - k[-2]) / ((n[-1] / n[-2]) ** p - 1), "p = %.2f" % p
        errors = "  ".join("%g: %+.1f %%" % (ni, 100 * (ki / k_inf - 1)) for ni, ki in zip(n, k))
        print("%s %s %% %s: K∞ = %.4e (%s)  %s" % (walls, degree, axis, k_inf, how, errors))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
