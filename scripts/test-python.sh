#!/usr/bin/env bash
# The `calsim` Python package's tests (python/tests) against its built wheel, as CI runs them:
# a fresh venv, maturin and the test requirements from PyPI, the abi3 wheel built and
# installed, then pytest, comparing with the calsim CLI of the same checkout.
#
#   scripts/test-python.sh                            # CI: wheel in the dev profile (see below)
#   CALSIM_WHEEL_PROFILE=release scripts/test-python.sh   # the profile `pip install ./python` uses
#
# The wheel builds into the root target directory, in the dev profile by default, the profile
# `cargo test` builds in: the calsim library and its dependencies compiled for the tests are
# reused and only PyO3 and the bindings compile (a release wheel compiles everything again).
# The solvers give the same numbers in both profiles (the tests compare with the dev CLI).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
start=$(date +%s)
profile="${CALSIM_WHEEL_PROFILE:-dev}"
venv="${CALSIM_PYTHON_VENV:-$root/target/python-venv}"
wheels="$root/target/python-wheels"

python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  "maturin>=1.7,<2" numpy pytest
echo "test-python: venv ready after $(( $(date +%s) - start )) s"

rm -rf "$wheels"
CARGO_TARGET_DIR="$root/target" "$venv/bin/maturin" build --quiet \
  --manifest-path python/Cargo.toml --profile "$profile" \
  --interpreter "$venv/bin/python" --compatibility linux --out "$wheels"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall \
  --no-deps "$wheels"/calsim-*.whl
echo "test-python: wheel built and installed after $(( $(date +%s) - start )) s"

# The CLI the tests compare with (already built by `cargo test` in CI).
cargo build --quiet --bin calsim
# From a directory without the package's sources, so that `import calsim` is the wheel.
cd "$root/target"
CALSIM_BIN="$root/target/debug/calsim" "$venv/bin/python" -m pytest -q -p no:cacheprovider \
  "$root/python/tests"
echo "test-python: total $(( $(date +%s) - start )) s"
