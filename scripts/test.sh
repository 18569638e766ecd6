#!/usr/bin/env bash
# Run every test: the Rust core (cargo test), then the Python package (pytest, doctests included).
#
# The property tests are reproducible by default (a fixed proptest seed, derandomized
# hypothesis), so a run on CI tests exactly what passed here. PGCAD_FUZZ=1 draws fresh
# random cases (more of them) to look for new failures; add each one found to a corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ -n "${PGCAD_FUZZ:-}" ]]; then
    export PROPTEST_CASES="${PROPTEST_CASES:-4000}"
else
    export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261213}"
fi
cargo test --manifest-path crates/pgcad-core/Cargo.toml --release
python3 -m pytest "$@"
