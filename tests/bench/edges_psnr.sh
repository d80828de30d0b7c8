#!/usr/bin/env bash
# PSNR of a store against the exact surface (issue 14's table): for each
# view and shading path, dpview --headless renders the store and the
# `reference` path, and dpcompare prints foreground / interior dB.
# Usage: tests/bench/edges_psnr.sh BIN STORE.dps [PATHS] [VIEWS]
#   PATHS default "dp dp-analytic ellipse rect", VIEWS "three-quarter front top".
set -euo pipefail
bin=$1 store=$2
paths=${3:-"dp dp-analytic ellipse rect"}
views=${4:-"three-quarter front top"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for view in $views; do
  "$bin/dpview" --store "$store" --headless --view "$view" --shading reference --out "$tmp/ref.png" >/dev/null
  for path in $paths; do
    "$bin/dpview" --store "$store" --headless --view "$view" --shading "$path" --out "$tmp/$path.png" >/dev/null
    "$bin/dpcompare" --json "$tmp/$path.png" "$tmp/ref.png" |
      python3 -c "import json,sys; d=json.load(sys.stdin); print('$view $path', ' '.join(f'{k}={d[k]}' for k in d if 'psnr' in k or 'hole' in k))"
  done
done
