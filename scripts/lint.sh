#!/usr/bin/env bash
# Static checks: ruff (lint + format) on the Python code and mypy on the package.
set -euo pipefail
cd "$(dirname "$0")/.."
ruff check python/pgcad tests benchmarks examples docs/scripts
ruff format --check python/pgcad tests benchmarks examples docs/scripts
mypy
