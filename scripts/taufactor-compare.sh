#!/usr/bin/env bash
# Diffusive tortuosity factor: calsim's native solver vs TauFactor on the same random-sphere
# image (200³, 50 % porosity, overlapping spheres of radius 10 voxels, seed 42).
#
#   scripts/taufactor-compare.sh [N]          # N defaults to 200
#   TAUFACTOR_PYTHON=/path/to/python scripts/taufactor-compare.sh
#
# TauFactor (PyPI `taufactor`, pulls a multi-GB torch) is not installed by calsim: install it in
# a venv (`python3 -m venv /opt/taufactor-venv && /opt/taufactor-venv/bin/pip install taufactor`), point
# TAUFACTOR_PYTHON at a python that has it; without it only calsim's numbers are printed.
# Both use fixed concentrations on planes just outside the image and no-flux side walls.
set -euo pipefail
cd "$(dirname "$0")/.."
N="${1:-200}"
IMG="${TMPDIR:-/tmp}/calsim-random-spheres-$N.npy"
uptime
CALSIM_WRITE_IMAGE="$IMG" CALSIM_PERF_N="$N" \
  cargo test --test flow_perf write_random_sphere_image -- --ignored --nocapture 2>&1 | grep -E '^wrote'
for threads in 1 2; do
  CALSIM_TAU_IMAGE="$IMG" CALSIM_TAU_THREADS=$threads /usr/bin/time -v \
    cargo test --test flow_perf tau_factor_of_image -- --ignored --nocapture 2>&1 \
    | grep -E '^(image|calsim tau)|Maximum resident|Elapsed \(wall'
done
PY="${TAUFACTOR_PYTHON:-python3}"
if "$PY" -c 'import taufactor' 2>/dev/null; then
  for threads in 1 2; do
    OMP_NUM_THREADS=$threads /usr/bin/time -v "$PY" scripts/taufactor-run.py "$IMG" "$threads" 2>&1 \
      | grep -E '^taufactor|Maximum resident|Elapsed \(wall'
  done
else
  echo "taufactor not importable by $PY: set TAUFACTOR_PYTHON to compare"
fi
