#!/usr/bin/env bash
# Install pgcad in editable mode with every development extra (Rust core built by maturin).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --upgrade pip >/dev/null
python3 -m pip install -e ".[dev]"
