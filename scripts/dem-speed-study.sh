#!/usr/bin/env bash
# Quasi-static acceleration study: porosity per degree at several plate-speed scales
# on a preset (default sphere-10um), native DEM engine. Prints one block per scale
# (plate pressure, inertial number, the plate-gap porosity, and the pore stage's voxel
# and geometric porosity of each packing at the preset's voxel size), then a table of
# the voxel porosity per degree at every scale and its largest change against the
# first scale given (the reference, normally 1 = the seed's 0.01 m/s).
#   scripts/dem-speed-study.sh [preset] [scale ...]
# The default is dem.speed_scale = 10. Scale 1 is ~1.5 M steps (minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-sphere-10um}
shift || true
scales=${*:-1 10 100}
out=$(mktemp -d)
cargo test -q --test dem_study --no-run
for s in $scales; do
  echo "== preset $preset speed_scale $s"
  DEM_PRESET="$preset" DEM_SPEED_SCALE="$s" \
    cargo test -q --test dem_study -- --ignored --nocapture 2>&1 | grep -E '^(count|deg|warning)' \
    | tee "$out/$s.txt"
done
echo "== voxel porosity per degree (pore stage); |change| against speed_scale ${scales%% *}"
ref=${scales%% *}
for s in $scales; do
  awk -v s="$s" '/^deg/ { for (i = 1; i <= NF; i++) if ($i == "voxel_porosity") print s, $2, $(i + 1) }' "$out/$s.txt"
done | awk -v ref="$ref" '
  { v[$1 " " $2] = $3; if (!($1 in seen)) { seen[$1] = 1; order[++ns] = $1 }
    if (!($2 in dseen)) { dseen[$2] = 1; degs[++nd] = $2 } }
  END {
    printf "%-8s", "degree"; for (k = 1; k <= ns; k++) printf " %14s", "scale " order[k]; printf "\n";
    for (d = 1; d <= nd; d++) {
      printf "%-8s", degs[d];
      for (k = 1; k <= ns; k++) {
        x = v[order[k] " " degs[d]]; r = v[ref " " degs[d]];
        if (order[k] == ref) printf " %14.5f", x; else printf " %7.5f (%+.4f)", x, x - r;
      }
      printf "\n";
    }
    for (k = 1; k <= ns; k++) if (order[k] != ref) {
      m = 0; for (d = 1; d <= nd; d++) { dd = v[order[k] " " degs[d]] - v[ref " " degs[d]]; if (dd < 0) dd = -dd; if (dd > m) m = dd }
      printf "scale %s vs %s: largest |change| %.5f -> %s 0.005\n", order[k], ref, m, (m < 0.005 ? "below" : "NOT below")
    }
  }'
rm -rf "$out"
