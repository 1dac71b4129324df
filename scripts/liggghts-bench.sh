#!/bin/sh
# Time the LIGGGHTS engine on the sphere-10um preset to 10 % (minutes of CPU).
# Usage: scripts/liggghts-bench.sh [DIR]   (run directory kept in DIR, default target/calsim-liggghts-bench)
set -e
cd "$(dirname "$0")/.."
CALSIM_BENCH_DIR="${1:-$PWD/target/calsim-liggghts-bench}" \
  cargo test --test liggghts_bench -- --ignored --nocapture
