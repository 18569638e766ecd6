#!/usr/bin/env bash
# Install Debian's Chromium when it is missing (for `pgcad render`, the demo picture and the
# browser tests). Safe to run again: does nothing when /usr/bin/chromium exists.
set -euo pipefail
# Debian's chromium (software WebGL through SwiftShader); pgcad drives it over its DevTools
# pipe (Playwright, from the `dev` extra, only for the interactive page tests; never run
# `playwright install`, it downloads browsers). Skipped when apt-get is absent; a failure
# only makes the picture and the browser tests skip.
if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null 2>&1; then
    if [ "$(id -u)" = "0" ]; then
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
            || echo "chromium.sh: could not install chromium; the viewer browser tests will skip" >&2
    else
        echo "chromium.sh: not root, chromium not installed (apt-get install -y chromium)" >&2
    fi
fi
