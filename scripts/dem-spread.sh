#!/bin/sh
# Pressure of a settled bed calendered natively (like-for-like model: bonds off,
# liggghts_compat) at several time steps that differ only in their last digits: the
# spread is the bed's own chaotic sensitivity (docs/dem.md). LIGGGHTS=1 adds a
# LIGGGHTS run at the first time step.
# Usage: scripts/dem-spread.sh RUNDIR SPEED_SCALE DT[,DT...]
#   e.g. scripts/dem-spread.sh D/run 10 9e-11,8.999999999999997e-11
set -e
cd "$(dirname "$0")/.."
CALSIM_SPREAD_RUN="$1" CALSIM_SPREAD_SPEED="$2" CALSIM_SPREAD_DT="$3" CALSIM_SPREAD_LIGGGHTS="${LIGGGHTS:-0}" \
  cargo test --test dem_spread -- --ignored --nocapture 2>&1 | grep -oE "(native|liggghts) dt .*|panicked.*|test result.*"
