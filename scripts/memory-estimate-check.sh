#!/usr/bin/env bash
# The memory estimate of `calsim transport` (src/flow/memory.rs::solve_peak_bytes) against the
# measured peak RSS, on random sphere packings N³ (scripts/random-spheres.py, radius N/20,
# seed 42), printing a markdown table (docs/performance.md, "Memory estimate against measured
# peaks").
#
#   scripts/memory-estimate-check.sh [N ...]     # N defaults to 64 96 128 192
#   CALSIM=path/to/calsim POROSITY=0.5 scripts/memory-estimate-check.sh 128 256
#
# CALSIM (default target/release/calsim) is the binary measured, POROSITY (default 0.4) the
# packing's target porosity, CALSIM_PYTHON (default /opt/calsim-venv/bin/python) a python with
# numpy, THREADS (default 2) the -j of the solves. Per N: the estimate from the refusal
# message of `--max-memory 1` (exit 2), then `/usr/bin/time -v calsim transport IMG
# --voxel-size 1e-6 --json -j THREADS` along x alone and along x, y, z. Timings are wall time
# on whatever else the machine runs: quote the load average (printed per run) with them.
set -euo pipefail
cd "$(dirname "$0")/.."
calsim="${CALSIM:-target/release/calsim}"
py="${CALSIM_PYTHON:-/opt/calsim-venv/bin/python}"
porosity="${POROSITY:-0.4}"
threads="${THREADS:-2}"
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(64 96 128 192)
[ -x /usr/bin/time ] || { echo "needs /usr/bin/time (GNU time, package 'time')" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# "465 MiB" / "3.39 GiB" → bytes.
to_bytes() {
  awk -v v="$1" -v u="$2" 'BEGIN { printf "%.0f", v * (u == "GiB" ? 2^30 : 2^20) }'
}
# Bytes → "465 MiB" (MiB at every size, to compare rows).
mib() { awk -v b="$1" 'BEGIN { printf "%.0f MiB", b / 2^20 }'; }
load1() { cut -d' ' -f1 /proc/loadavg; }

# One measured run: sets rss (bytes), wall (as time prints it) and load ("start → end").
measure() {
  local img=$1 axes=$2 l0
  l0=$(load1)
  /usr/bin/time -v -o "$dir/time" "$calsim" transport "$img" --voxel-size 1e-6 --json \
    --axes "$axes" -j "$threads" >"$dir/out.json"
  rss=$(($(awk -F': ' '/Maximum resident set size/ { print $2 }' "$dir/time") * 1024))
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { print $2 }' "$dir/time")
  load="$l0 → $(load1)"
}

echo "calsim: $("$calsim" --version), $threads threads, target porosity $porosity; $(uptime)"
echo
echo "| N | voxels | porosity | unknowns | estimate | peak RSS x | x / estimate | wall x | load x | peak RSS x, y, z | x, y, z / estimate | wall x, y, z | load x, y, z |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  img="$dir/rs$n.npy"
  read -r _ por _ unknowns < <("$py" scripts/random-spheres.py "$n" "$porosity" "$img")
  set +e
  msg=$("$calsim" transport "$img" --voxel-size 1e-6 --axes x --max-memory 1 2>&1)
  rc=$?
  set -e
  est=$(sed -n 's/.*needs about \([0-9.]*\) \([MG]iB\) (estimate).*/\1 \2/p' <<<"$msg")
  if [ "$rc" -ne 2 ] || [ -z "$est" ]; then
    echo "expected exit 2 with the estimate, got $rc: $msg" >&2
    exit 1
  fi
  est_b=$(to_bytes $est)
  measure "$img" x
  rss_x=$rss wall_x=$wall load_x=$load
  measure "$img" x,y,z
  rss_xyz=$rss wall_xyz=$wall load_xyz=$load
  ratio() { awk -v a="$1" -v b="$est_b" 'BEGIN { printf "%.2f", a / b }'; }
  echo "| $n³ | $((n * n * n)) | $por | $unknowns | $(mib "$est_b") | $(mib "$rss_x") | $(ratio "$rss_x") | $wall_x | $load_x | $(mib "$rss_xyz") | $(ratio "$rss_xyz") | $wall_xyz | $load_xyz |"
  rm -f "$img"
done
