#!/usr/bin/env python3
"""TauFactor's CPU solver on a calsim .npy mask (1 = solid, axis 0 = x), along x, y and z.

usage: taufactor-run.py IMAGE.npy [THREADS]
TauFactor solves along array axis 0; the image is transposed for y and z.
"""
import sys
import time

import numpy as np
import taufactor as tau
import torch

path = sys.argv[1]
threads = int(sys.argv[2]) if len(sys.argv) > 2 else 1
torch.set_num_threads(threads)
solid = np.load(path) != 0
pore = (~solid).astype(np.float32)
for name, axes in (("x", (0, 1, 2)), ("y", (1, 0, 2)), ("z", (2, 1, 0))):
    img = np.ascontiguousarray(np.transpose(pore, axes))
    t0 = time.time()
    s = tau.Solver(img, device="cpu")
    s.solve(verbose=False)
    # TauFactor returns one value per batch entry; numpy 2 refuses float() of a 1-element array.
    t = float(np.asarray(s.tau).ravel()[0])
    print(f"taufactor tau {name} = {t:.5f} ({time.time() - t0:.2f} s, {threads} threads)")
