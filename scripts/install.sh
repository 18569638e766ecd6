#!/usr/bin/env bash
# Install pgcad in editable mode with every development extra (Rust core built by maturin).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --upgrade pip >/dev/null

# Headless Chromium for `pgcad render` and the browser tests (scripts/chromium.sh).
bash scripts/chromium.sh

python3 -m pip install -e ".[dev]"

# --- pgcad io: Khronos glTF validator and CesiumJS for tests/io (npm gltf-validator, cesium)
# Installs tests/io/node/node_modules from its package-lock.json; tests/io/test_gltf.py
# runs the validator through node (tests/io/node/validate.js), tests/io/test_tiles3d_cesium.py
# serves CesiumJS to headless Chromium. Without node/npm those tests skip with a reason.
if command -v npm >/dev/null 2>&1; then
    npm ci --prefix tests/io/node --no-audit --no-fund --loglevel=error \
        || echo "install.sh: npm ci failed; the glTF validator tests will skip" >&2
else
    echo "install.sh: npm not found; the glTF validator tests will skip" >&2
fi
# --- end pgcad io ----------------------------------------------------------------------

# --- 3D Tiles validator (CesiumGS), used by tests/io/test_tiles3d.py -----------------------
# Not on the npm registry: ../shared/tools/3d-tiles-validator/install.sh copies its build to
# ${TILES_VALIDATOR_HOME:-~/.cache/3d-tiles-validator} and fetches its npm dependencies
# there, once. Without it (or without npm) the validator tests skip with a reason.
TILES_VALIDATOR_INSTALL="$(cd .. && pwd)/shared/tools/3d-tiles-validator/install.sh"
if [ -f "$TILES_VALIDATOR_INSTALL" ] && command -v npm >/dev/null 2>&1; then
    bash "$TILES_VALIDATOR_INSTALL" \
        || echo "install.sh: 3d-tiles-validator install failed; its tests will skip" >&2
else
    echo "install.sh: no $TILES_VALIDATOR_INSTALL (or no npm); the 3D Tiles validator tests will skip" >&2
fi
# --- end 3D Tiles validator ---------------------------------------------------------------

# --- cjval: the official CityJSON validator, used by tests/io/test_cityjson.py ---------------
# (tests skip when it is missing). Takes a few minutes to compile; skipped if already on PATH.
if ! command -v cjval >/dev/null 2>&1 && [ ! -x "${CARGO_HOME:-$HOME/.cargo}/bin/cjval" ]; then
    if command -v cargo >/dev/null 2>&1; then
        cargo install cjval --features build-binary \
            || echo "install.sh: cargo install cjval failed; CityJSON validation tests will skip" >&2
    else
        echo "install.sh: cargo not found, skipping cjval (CityJSON validation tests will skip)" >&2
    fi
fi
# --- end cjval ---------------------------------------------------------------------------------
