#!/usr/bin/env bash
# A store does not depend on the number of threads that built it: sampling
# runs patches, simplification tiles and the hierarchy nodes on DP_THREADS
# threads, each into its own slot, so one thread and two give the same bytes.
# Grid 92 is 270,848 sampled DPs, over the default tile (262,144), so two
# tiles and the border fix-up run; --levels 0 builds the hierarchy.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

build() { DP_THREADS=$1 timeout 240 "$bin/dpbuild" teapot -o "$tmp/$2" "${@:3}" -q --json > "$tmp/$2.json"; }
build 1 one.dps --grid 92
build 2 two.dps --grid 92
check "grid 92 (two tiles): kept some DPs" test "$(json_number "$tmp/one.dps.json" dps)" -gt 0
check "grid 92 (two tiles): one thread and two write the same bytes" cmp -s "$tmp/one.dps" "$tmp/two.dps"
build 1 one_h.dps --grid 40 --levels 0
build 2 two_h.dps --grid 40 --levels 0
check "hierarchy (--levels 0): several levels" grep -q '"levels":\[[0-9]*,' "$tmp/one_h.dps.json"
check "hierarchy (--levels 0): one thread and two write the same bytes" cmp -s "$tmp/one_h.dps" "$tmp/two_h.dps"
echo "$pass passed, $failures failed"
test "$failures" -eq 0
