#!/usr/bin/env bash
# Rebuild the bundled viewer: python/pgcad/viewer/static/viewer.js (three.js + app, one file).
# Needs node + npm once, at build time only; the Python package never runs node.
#   bash viewer/build.sh            # npm ci (if needed) + esbuild bundle
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x node_modules/.bin/esbuild ]; then
    npm ci --no-audit --no-fund
fi
out=../python/pgcad/viewer/static/viewer.js
node_modules/.bin/esbuild src/main.js --bundle --minify --format=iife --target=es2020 \
    --legal-comments=eof --charset=utf8 --outfile="$out.tmp" --log-level=warning
mv "$out.tmp" "$out"
ls -l "$out"
