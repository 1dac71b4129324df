#!/usr/bin/env bash
# Calender every built-in preset (or the ones named) with the native DEM engine through the
# CLI, as a user would, and print one table row per preset: bodies kept, steps, wall and CPU
# time, porosity at 0 and 30 %, top-plate pressure at 30 %, bonds broken, the largest inertial
# number. Checks that `calsim run RUNDIR --stop-after dem` calenders every preset.
#
# Usage: scripts/dem-presets.sh [PRESET...]      (default: every preset `calsim presets` lists)
# Env:   CALSIM_BIN (default target/debug/calsim, built if missing), OUT (default
#        target/calsim-dem-presets; run directories are kept there), THREADS (rayon threads,
#        default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${CALSIM_BIN:-target/debug/calsim}"
OUT="${OUT:-$PWD/target/calsim-dem-presets}"
THREADS="${THREADS:-2}"
[ -x "$BIN" ] || cargo build --bin calsim
mkdir -p "$OUT"
if [ "$#" -gt 0 ]; then
  presets=("$@")
else
  mapfile -t presets < <("$BIN" presets | awk 'NR > 1 { print $1 }')
fi

printf '| preset | bodies 0 / 30 %% | steps | wall s | CPU s | porosity 0 / 30 %% | P(30 %%) Pa | bonds broken / formed | max I |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
for p in "${presets[@]}"; do
  dir="$OUT/$p"
  rm -rf "$dir"
  "$BIN" init "$dir" --preset "$p" >/dev/null
  "$BIN" prepare "$dir/case.toml" -o "$dir/run" >/dev/null
  # DEM, then the (cheap) pore stage for the porosity of each packing.
  /usr/bin/time -f '%e %U %S' -o "$dir/time.txt" \
    env RAYON_NUM_THREADS="$THREADS" "$BIN" run "$dir/run" --stop-after dem >"$dir/run.log" 2>&1
  "$BIN" run "$dir/run" --stop-after pore >>"$dir/run.log" 2>&1
  python3 - "$p" "$dir" <<'EOF'
import json, sys
name, d = sys.argv[1], sys.argv[2]
wall, user, sys_ = (float(v) for v in open(f"{d}/time.txt").read().split()[-3:])
dem = json.load(open(f"{d}/run/dem/dem.json"))
pk = {deg: json.load(open(f"{d}/run/dem/packing-{deg}.json")) for deg in (0, 30)}
pore = {deg: json.load(open(f"{d}/run/pore/{deg}/pore.json")) for deg in (0, 30)}
count = lambda p: len(p["bodies"]) or len(p["spheres"])
inertial = [i for i in dem["inertial_number"] if i is not None]
print(f"| {name} | {count(pk[0])} / {count(pk[30])} | {dem['steps']} | {wall:.0f} | {user + sys_:.0f} "
      f"| {pore[0]['porosity']:.4f} / {pore[30]['porosity']:.4f} | {pk[30]['top_pressure_pa']:.3e} "
      f"| {dem['bonds_broken'][-1]} / {dem['bonds_formed']} | {max(inertial):.1e} |")
EOF
done
