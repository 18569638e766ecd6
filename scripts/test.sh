#!/usr/bin/env bash
# Run every test: the Rust core (cargo test), then the Python package (pytest, doctests included).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --manifest-path crates/pgcad-core/Cargo.toml --release
python3 -m pytest "$@"
