#!/usr/bin/env bash
# Convergence of the bulk permeability with the voxel size, staircase and sub-voxel walls
# (docs/bulk.md, "Resolution").
#
#   scripts/bulk-convergence.sh CASE.toml WORKDIR [VOXELS_PER_DIAMETER...]
#
# Runs the DEM of CASE once (native), then the pore and flow stages on the same packings at
# every requested resolution (default 8 12 16 24) with both wall treatments, the companion
# solve switched off, and prints one table row per resolution, wall treatment, degree and
# direction: voxel size, voxels per diameter, bulk K, confined K. The case's `diameter_um`
# must be a single number (the resolution is counted in it; ellipsoids: the short axis, and
# the voxels per equal-volume diameter are printed). WALLS="staircase subvoxel" (default both)
# picks the wall treatments. Needs `calsim` on PATH (or CALSIM=path/to/calsim).
set -euo pipefail
case_file=$1
work=$2
shift 2
resolutions=${*:-8 12 16 24}
calsim=${CALSIM:-calsim}
mkdir -p "$work"
d_um=$(sed -n 's/^diameter_um *= *\([0-9.]*\).*/\1/p' "$case_file" | head -1)
[ -n "$d_um" ] || { echo "bulk-convergence: $case_file has no single diameter_um" >&2; exit 2; }

# One DEM run, shared by every resolution (the DEM does not depend on [pore] or [flow]).
base=$work/dem
if [ ! -f "$base/dem/manifest.json" ]; then
  "$calsim" prepare "$case_file" -o "$base" --force >/dev/null
  "$calsim" run "$base" --stop-after dem --quiet
fi

with_keys() { # case file with [pore] voxel_size_um and [flow] keys replaced
  local voxel=$1 subvoxel=$2
  python3 - "$case_file" "$voxel" "$subvoxel" <<'EOF'
import re, sys
text = open(sys.argv[1]).read()
voxel, subvoxel = sys.argv[2], sys.argv[3]
text = re.sub(r"(?m)^voxel_size_um *=.*$", "", text)
text = re.sub(r"(?m)^\[pore\]\s*$", "[pore]\nvoxel_size_um = %s" % voxel, text)
if "[pore]" not in text:
    text += "\n[pore]\nvoxel_size_um = %s\n" % voxel
text = re.sub(r"(?m)^(subvoxel|resolution_check) *=.*$", "", text)
flow = "subvoxel = %s\nresolution_check = false" % subvoxel
if re.search(r"(?m)^\[flow\]\s*$", text):
    text = re.sub(r"(?m)^\[flow\]\s*$", "[flow]\n" + flow, text)
else:
    text += "\n[flow]\n" + flow + "\n"
print(text)
EOF
}

echo "| walls | voxels per diameter | voxel µm | degree % | K_xx bulk | K_yy bulk | K_zz bulk | K_xx confined | K_zz confined | wall s |"
echo "|---|---|---|---|---|---|---|---|---|---|"
walls=${WALLS:-staircase subvoxel}
for n in $resolutions; do
  voxel=$(python3 -c "print(round($d_um / $n, 6))")
  for w in $walls; do
    case $w in staircase) subvoxel=false ;; subvoxel) subvoxel=true ;; *) echo "bulk-convergence: WALLS: $w is neither staircase nor subvoxel" >&2; exit 2 ;; esac
    run=$work/n$n-$subvoxel
    with_keys "$voxel" "$subvoxel" >"$work/case-n$n-$subvoxel.toml"
    "$calsim" prepare "$work/case-n$n-$subvoxel.toml" -o "$run" --force >/dev/null 2>&1
    rm -rf "$run/dem"
    cp -a "$base/dem" "$run/dem"
    start=$(date +%s)
    "$calsim" run "$run" --quiet >/dev/null
    elapsed=$(( $(date +%s) - start ))
    "$calsim" collect "$run" >/dev/null
    python3 - "$run/results/results.csv" "$n" "$voxel" "$subvoxel" "$elapsed" <<'EOF'
import csv, sys
walls = "sub-voxel" if sys.argv[4] == "true" else "staircase"
for r in csv.DictReader(open(sys.argv[1])):
    g = lambda k: (("%.4e" % float(r[k])) if r.get(k) else "–")
    print("| %s | %.1f | %s | %s | %s | %s | %s | %s | %s | %s |" % (walls, float(r["voxels_per_diameter"]), sys.argv[3], r["degree_pct"],
          g("permeability_xx_m2"), g("permeability_yy_m2"), g("permeability_zz_m2"),
          g("permeability_xx_confined_m2"), g("permeability_zz_confined_m2"), sys.argv[5]))
EOF
  done
done
