#!/bin/sh
# Parity 6c at 30 % on an ensemble of beds (docs/dem.md, "Parity 6c at 30 %: an ensemble"):
# K independent 55-clump ellipsoid beds (insertion seeds FIRST … FIRST+K−1), each settled
# and calendered by LIGGGHTS and calendered by the native engine from LIGGGHTS' degree-0
# packing; prints per degree the per-bed table and the paired statistics with the
# decision on the 30 % criteria. One bed at a time, LIGGGHTS serial, native on one thread,
# at nice 5. Beds already run are reused from the cache directory.
# Usage: scripts/dem-parity-ensemble.sh [K [CACHE_DIR [FIRST_SEED]]]
#   e.g. scripts/dem-parity-ensemble.sh 8 target/dem-parity-ensemble
# FRESH=1 in the environment: LIGGGHTS drops its settling contact histories before
# calendering, as the native engine starts fresh (give it its own CACHE_DIR).
set -e
cd "$(dirname "$0")/.."
K="${1:-8}"
DIR="${2:-$PWD/target/dem-parity-ensemble}"
FIRST="${3:-1}"
mkdir -p "$DIR"
CALSIM_ENSEMBLE_BEDS="$K" CALSIM_ENSEMBLE_FIRST_SEED="$FIRST" CALSIM_TEST_KEEP="$DIR" \
  CALSIM_ENSEMBLE_FRESH="${FRESH:-0}" \
  RAYON_NUM_THREADS=1 exec nice -n 5 cargo test --test dem_parity_studies multisphere_ensemble -- --ignored --nocapture
