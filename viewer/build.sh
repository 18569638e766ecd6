#!/usr/bin/env bash
# Rebuild the bundled viewer (three.js + app, one file each):
#   python/pgcad/viewer/static/viewer.js   the page (IIFE, for <script>)
#   python/pgcad/viewer/static/widget.js   the notebook widget's module (ESM, mount/render)
# Needs node + npm once, at build time only; the Python package never runs node.
#   bash viewer/build.sh            # npm ci (if needed) + esbuild bundles
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x node_modules/.bin/esbuild ]; then
    npm ci --no-audit --no-fund
fi
static=../python/pgcad/viewer/static
bundle() {  # entry format out
    node_modules/.bin/esbuild "src/$1" --bundle --minify --format="$2" --target=es2020 \
        --legal-comments=eof --charset=utf8 --outfile="$static/$3.tmp" --log-level=warning
    mv "$static/$3.tmp" "$static/$3"
    ls -l "$static/$3"
}
bundle main.js iife viewer.js
bundle widget.js esm widget.js
