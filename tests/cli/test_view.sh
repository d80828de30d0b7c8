#!/usr/bin/env bash
# dpview and dpcompare through their real binaries (headless EGL).
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

check "dpview --help" bash -c "'$bin/dpview' --help | grep -q -- --shading"
check "dpcompare --help" bash -c "'$bin/dpcompare' --help | grep -q -- --normals"
"$bin/dpbuild" sphere8 -o "$tmp/s.dps" --grid 20 --no-simplify -q

"$bin/dpview" --headless --store "$tmp/missing.dps" --out "$tmp/x.png" 2> "$tmp/err.txt"
check "missing store fails" test $? -ne 0
check "missing store named" grep -q "missing.dps" "$tmp/err.txt"
"$bin/dpview" --headless --store "$tmp/s.dps" --shading nope --out "$tmp/x.png" 2> "$tmp/err.txt"
check "bad shading fails" test $? -ne 0
check "bad shading named" grep -q "unknown --shading 'nope'" "$tmp/err.txt"
"$bin/dpview" --headless --store "$tmp/s.dps" --size 0x5 --out "$tmp/x.png" 2> /dev/null
check "bad size fails" test $? -ne 0
"$bin/dpview" --headless --store "$tmp/s.dps" --eye 1,2 --out "$tmp/x.png" 2> /dev/null
check "bad eye fails" test $? -ne 0

"$bin/dpview" --headless --store "$tmp/s.dps" --size 160x120 --frames 2 --stats "$tmp/dp.json" \
  --out "$tmp/dp.png" --normals-out "$tmp/dp.pfm"
check "dp render exit 0" test $? -eq 0
check "dp png written" test -s "$tmp/dp.png"
check "stats frames" test "$(json_field "$tmp/dp.json" frames)" = 2
check "stats dps" test "$(json_field "$tmp/dp.json" dps)" = $((8 * 400))
check "stats renderer" grep -q '"renderer"' "$tmp/dp.json"
"$bin/dpview" --headless --store "$tmp/s.dps" --size 160x120 --shading reference --out "$tmp/ref.png" \
  --normals-out "$tmp/ref.pfm"
check "reference render exit 0" test $? -eq 0

"$bin/dpcompare" "$tmp/ref.png" "$tmp/ref.png" --json > "$tmp/same.json"
check "identical images: high finite PSNR" awk -v q="$(json_field "$tmp/same.json" psnr_foreground)" 'BEGIN { exit !(q > 140) }'
"$bin/dpcompare" "$tmp/dp.png" "$tmp/ref.png" --json > "$tmp/cmp.json"
check "dp against reference: PSNR above 25" awk -v q="$(json_field "$tmp/cmp.json" psnr_interior)" 'BEGIN { exit !(q > 25) }'
"$bin/dpcompare" --normals "$tmp/dp.pfm" "$tmp/ref.pfm" --json > "$tmp/n.json"
check "normal error below 5 degrees" awk -v a="$(json_field "$tmp/n.json" mean_degrees)" 'BEGIN { exit !(a < 5) }'
"$bin/dpcompare" "$tmp/dp.png" "$tmp/missing.png" 2> "$tmp/err.txt"
check "missing image fails" test $? -ne 0

# A model 1e6 from the world origin: dpbuild gives it a store origin beside
# it, dpinfo prints it, and dpview, given the world camera that sees it as
# the unmoved sphere is seen, draws the same picture (the renderer only sees
# positions relative to the origin; in world floats they would round to 0.06).
awk 'NF == 3 { printf "%.17g %.17g %.17g\n", $1 + 1e6, $2, $3; next } { print }' \
  "$(dirname "$0")/../../data/models/sphere8_generated.bpt" > "$tmp/far.bpt"
"$bin/dpbuild" "$tmp/far.bpt" -o "$tmp/far.dps" --grid 20 --no-simplify -q
check "far store built" test -s "$tmp/far.dps"
"$bin/dpinfo" "$tmp/far.dps" --json > "$tmp/far.json"
check "dpinfo reports the origin" grep -q '"origin":\[1000000.0,0.0,0.0\]' "$tmp/far.json"
check "dpinfo prints the origin" bash -c "'$bin/dpinfo' '$tmp/far.dps' | grep -q 'origin 1000000, 0, 0'"
for shading in dp reference; do
  "$bin/dpview" --headless --store "$tmp/s.dps" --model sphere8 --shading $shading --size 160x120 \
    --eye 3,-4,2 --target 0.1,0,0 --out "$tmp/near_$shading.png"
  "$bin/dpview" --headless --store "$tmp/far.dps" --model "$tmp/far.bpt" --shading $shading --size 160x120 \
    --eye 1000003,-4,2 --target 1000000.1,0,0 --out "$tmp/far_$shading.png"
  "$bin/dpcompare" "$tmp/far_$shading.png" "$tmp/near_$shading.png" --json > "$tmp/far_cmp.json"
  check "far $shading render matches the near one" \
    awk -v q="$(json_field "$tmp/far_cmp.json" psnr_foreground)" 'BEGIN { exit !(q > 40) }'
done

[ $failures -eq 0 ] && echo "all dpview/dpcompare checks passed"
exit $failures
