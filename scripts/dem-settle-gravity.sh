#!/usr/bin/env bash
# Settling-gravity study: the same preset (default sphere-10um), native DEM engine, settled
# under gravity x settle_gravity_scale for each scale given, then calendered as usual. Prints
# one block per scale (settling steps, the largest body speed while settling = the impact
# speed, bed height, and per degree the plate pressure and the pore stage's voxel and
# geometric porosity), niced.
#   scripts/dem-settle-gravity.sh [preset] [scale ...]      (default: sphere-10um 1e2 1e3 1e4)
# The default is 1e4 (`dem::params::DEFAULT_SETTLE_GRAVITY_SCALE`); small scales take longer
# (the fall time grows as 1/sqrt(g)).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-sphere-10um}
shift || true
scales=${*:-1e2 1e3 1e4}
cargo test -q --test dem_study --no-run
for g in $scales; do
  echo "== preset $preset settle_gravity_scale $g"
  DEM_PRESET="$preset" DEM_SETTLE_G="$g" RAYON_NUM_THREADS=1 \
    nice -n 10 cargo test -q --test dem_study -- --ignored --nocapture 2>&1 | grep -E '^(count|deg|warning)'
done
