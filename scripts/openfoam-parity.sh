#!/bin/sh
# Native vs OpenFOAM permeability and streamline tortuosity on the pore voxels of a
# finished run (docs/validation-openfoam.md, "Native vs OpenFOAM on the demo packing").
# Usage: scripts/openfoam-parity.sh RUNDIR [REFINE] [DEGREES] [AXES]
#   REFINE  comma list of voxel splits m (every voxel -> m^3 voxels, same geometry), default 1
#   DEGREES default 0,10,20,30; AXES default x,y,z
# e.g. calsim demo -o D && scripts/openfoam-parity.sh D/run 1,2 0 z
# m = 2 takes minutes per item on 2 cores (OpenFOAM with 2 MPI ranks).
set -eu
cd "$(dirname "$0")/.."
CALSIM_PARITY_RUN=$(realpath "$1") CALSIM_PARITY_REFINE=${2:-1} CALSIM_PARITY_DEGREES=${3:-0,10,20,30} \
CALSIM_PARITY_AXES=${4:-x,y,z} \
    cargo test --test openfoam_native_parity parity_table -- --ignored --nocapture 2>/dev/null | grep '^|'
