#!/bin/sh
# Regenerate the example figures of docs/report.md (docs/figures/*.png) from two demo
# runs (seeds 1 and 2) with the native engines and the native cell stage, and time the
# demo (the README's "about N s"). Needs a release build; takes about a minute on 2 cores.
# The PNGs are reduced to 900 px wide with Pillow from the PyBaMM venv (the full-size
# figures are 1800 px wide).
# Usage: scripts/docs-figures.sh [CALSIM_BINARY]
set -e
cd "$(dirname "$0")/.."
bin="${1:-target/release/calsim}"
py="${CALSIM_PYTHON:-/opt/calsim-venv/bin/python}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

echo "calsim demo:"
/usr/bin/time -f "  %e s wall, %U s user + %S s system" "$bin" demo -o "$work/a" --quiet
"$bin" run "$work/a/run" --cell native --quiet
"$bin" collect "$work/a/run" >/dev/null

"$bin" init "$work/b" --preset demo >/dev/null
sed -i 's/^seed = 1$/seed = 2/; s/^name = "demo"$/name = "demo-seed-2"/' "$work/b/case.toml"
"$bin" prepare "$work/b/case.toml" -o "$work/b/run" >/dev/null
"$bin" run "$work/b/run" --quiet >/dev/null
"$bin" collect "$work/a/run" "$work/b/run" -o "$work/both" >/dev/null

mkdir -p docs/figures
"$py" - "$work" <<'PY'
import sys
from PIL import Image
work = sys.argv[1]
pick = {
    "permeability.png": f"{work}/a/run/results/permeability.png",
    "top_pressure.png": f"{work}/a/run/results/top_pressure.png",
    "cell_discharge_dod.png": f"{work}/a/run/results/cell_discharge_dod.png",
    "tortuosity_vs_porosity_panels.png": f"{work}/both/tortuosity_vs_porosity.png",
}
for name, src in pick.items():
    im = Image.open(src)
    w = 900 if im.width < 2400 else 1200
    im = im.resize((w, round(im.height * w / im.width)), Image.LANCZOS)
    im = im.quantize(colors=64, method=Image.Quantize.MEDIANCUT)
    im.save(f"docs/figures/{name}", optimize=True)
    print(f"docs/figures/{name}: {im.width} x {im.height}")
PY
