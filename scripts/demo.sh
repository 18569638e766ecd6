#!/usr/bin/env bash
# The main job on a fresh machine: install pgcad (Rust core built by maturin; Dask for tiled
# runs) and a headless Chromium for the picture, then run `pgcad city --demo` (Helsinki:
# helsinki.glb, helsinki.png and the paper's Table 1). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --upgrade pip >/dev/null
bash scripts/chromium.sh
python3 -m pip install -e ".[scale]"
pgcad city --demo "$@"
