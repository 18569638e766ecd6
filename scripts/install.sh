#!/usr/bin/env bash
# Install pgcad in editable mode with every development extra (Rust core built by maturin).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --upgrade pip >/dev/null

# --- pgcad viewer: headless Chromium for `pgcad render` and tests/viewer --------------
# Debian's chromium (software WebGL through SwiftShader). Playwright comes from the
# `dev` extra below and drives this browser; never run `playwright install` (it
# downloads browsers). Skipped when /usr/bin/chromium exists or apt-get is absent;
# a failure only makes the browser tests skip.
if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null 2>&1; then
    if [ "$(id -u)" = "0" ]; then
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
            || echo "install.sh: could not install chromium; the viewer browser tests will skip" >&2
    else
        echo "install.sh: not root, chromium not installed (apt-get install -y chromium)" >&2
    fi
fi
# --- end pgcad viewer --------------------------------------------------------------------

python3 -m pip install -e ".[dev]"
