#!/bin/sh
# Wall time per discharge, native DFN vs PyBaMM DFN (whole Python process and
# solve only), side by side, median of CELL_BENCH_REPEATS (default 3) runs per
# condition; the table in docs/cell.md. Needs the PyBaMM venv. The dev profile
# is optimised (opt-level 2, dependencies 3), as for the numerical tests.
set -e
cd "$(dirname "$0")/.."
nice -n 10 cargo test --test cell_bench -- --ignored --nocapture --test-threads=1
