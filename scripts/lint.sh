#!/usr/bin/env bash
# Static checks, the same on CI (.ci/run) as for developers: ruff (lint and format) and
# mypy on the Python code, rustfmt and clippy (warnings are errors) on the Rust crates,
# and the typed stub python/pgcad/_core.pyi against the compiled module (mypy.stubtest).
# Every check runs; the script fails if any failed.
set -uo pipefail
cd "$(dirname "$0")/.."
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
    rustup component add rustfmt clippy
fi
status=0
check() {
    echo "lint: $*"
    "$@" || { echo "lint: FAILED: $*" >&2; status=1; }
}
PY_PATHS=(python/pgcad tests benchmarks examples docs/scripts)
check ruff check "${PY_PATHS[@]}"
check ruff format --check "${PY_PATHS[@]}"
check mypy
check cargo fmt --all --check
check cargo clippy --workspace --all-targets --release -- -D warnings
check python3 -m mypy.stubtest pgcad._core
exit $status
