#!/usr/bin/env bash
# Build the documentation site (mkdocs + material + mkdocstrings) into site/.
# --strict: any warning (a broken link, a missing page, a docstring mkdocstrings cannot
# parse) fails the build. Needs the `docs` extra: pip install -e '.[docs]'.
set -euo pipefail
cd "$(dirname "$0")/.."
export NO_MKDOCS_2_WARNING=1  # mkdocs-material's banner about MkDocs 2.0: not a build warning
exec python -m mkdocs build --strict --site-dir site "$@"
