#!/bin/sh
# Native DEM vs LIGGGHTS throughput on the same sphere deck and the same multi-sphere
# deck, one run, per core (native pinned to one thread, LIGGGHTS serial): prints
# sphere-steps per second of each engine and the ratio (target native >= 3x).
# About two minutes. Usage: scripts/bench-dem.sh
set -e
cd "$(dirname "$0")/.."
RAYON_NUM_THREADS=1 cargo test --test dem_bench native_vs_liggghts_throughput -- --ignored --exact --nocapture --test-threads 1 2>&1 \
  | grep -oE "(native threads|sphere deck|multi-sphere deck).*|panicked.*|test result.*"
