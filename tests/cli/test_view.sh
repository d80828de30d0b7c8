#!/usr/bin/env bash
# dpview and dpcompare through their real binaries (headless EGL).
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

expect_help "dpview --help" --shading "$bin/dpview" --help
expect_help "dpcompare --help" --normals "$bin/dpcompare" --help
timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/s.dps" --grid 20 --no-simplify -q

expect_fail "missing store: exit 1, named" 1 "io: .*missing.dps: cannot open" \
  "$bin/dpview" --headless --store "$tmp/missing.dps" --out "$tmp/x.png"
expect_fail "bad shading: exit 1, named" 1 "unknown --shading 'nope'" \
  "$bin/dpview" --headless --store "$tmp/s.dps" --shading nope --out "$tmp/x.png"
expect_fail "bad size: exit 1, named" 1 "--size must be WxH with 1..16384, got '0x5'" \
  "$bin/dpview" --headless --store "$tmp/s.dps" --size 0x5 --out "$tmp/x.png"
expect_fail "bad eye: exit 1, named" 1 "--eye must be three finite numbers x,y,z, got '1,2'" \
  "$bin/dpview" --headless --store "$tmp/s.dps" --eye 1,2 --out "$tmp/x.png"

timeout 120 "$bin/dpview" --headless --store "$tmp/s.dps" --size 160x120 --frames 2 --stats "$tmp/dp.json" \
  --out "$tmp/dp.png" --normals-out "$tmp/dp.pfm"
check "dp render exit 0" test $? -eq 0
check "dp png written" test -s "$tmp/dp.png"
check "stats frames" test "$(json_field "$tmp/dp.json" frames)" = 2
check "stats dps" test "$(json_field "$tmp/dp.json" dps)" = $((8 * 400))
check "stats renderer" grep -q '"renderer"' "$tmp/dp.json"
timeout 120 "$bin/dpcompare" "$tmp/dp.png" "$tmp/dp.png" --json > "$tmp/same.json"
check "identical images: high finite PSNR" awk -v q="$(json_field "$tmp/same.json" psnr_foreground)" 'BEGIN { exit !(q > 140) }'

# The dp picture and normals of this store (sphere8, grid 20, default delta, 160 x 120) against
# the reference, in each light mode. Measured (interior PSNR dB; normals: mean / p95 degrees):
#             dp       dp-analytic  ellipse  rect   square
#   both      55.84    56.07        39.45    29.32  30.19
#   diffuse   58.32    58.63        42.59    34.27  34.57
#   normals   0.12 / 0.17  0.08 / 0.14  0.95 / 1.84  2.95 / 4.42  3.88 / 9.28
# Bounds: interior 50 dB (both) and 52 dB (diffuse), 5.8 and 6.3 dB below dp, about 10 above the
# best splat; mean normal error 0.3 degree and p95 0.35 (2x dp, a third of the ellipses'). Foreground
# PSNR is not bounded here: the default delta overhangs the silhouette (dp 27.55 dB, ellipse 35.08;
# the render tests bound it at delta 0.03).
min_interior_both=50
min_interior_diffuse=52
# render_against_reference SHADING LIGHT: $tmp/SHADING_LIGHT.json (picture) and $tmp/SHADING.n.json (normals).
render_against_reference() {
  local shading=$1 light=$2
  timeout 120 "$bin/dpview" --headless --store "$tmp/s.dps" --size 160x120 --shading "$shading" --light "$light" \
    --out "$tmp/${shading}_$light.png" --normals-out "$tmp/$shading.pfm" &&
    timeout 120 "$bin/dpcompare" "$tmp/${shading}_$light.png" "$tmp/reference_$light.png" --json > "$tmp/${shading}_$light.json" &&
    timeout 120 "$bin/dpcompare" --normals "$tmp/$shading.pfm" "$tmp/reference.pfm" --json > "$tmp/$shading.n.json"
}
# dp_picture_verdict LIGHT JSON / dp_normals_verdict JSON: the bounds above; exit 0 accepted,
# 1 rejected, 2 no measurement in JSON (so a missing file is never taken for a rejection).
dp_picture_verdict() {
  local min=$min_interior_both
  [ "$1" = diffuse ] && min=$min_interior_diffuse
  awk -v q="$(json_field "$2" psnr_interior)" -v m="$min" 'BEGIN { if (q == "") exit 2; exit !(q >= m) }'
}
dp_normals_verdict() {
  awk -v a="$(json_field "$1" mean_degrees)" -v p="$(json_field "$1" p95_degrees)" \
    'BEGIN { if (a == "" || p == "") exit 2; exit !(a < 0.3 && p < 0.35) }'
}
# verdict_is WANT COMMAND...: COMMAND's exit status is WANT (0 accepted, 1 rejected).
verdict_is() { local want=$1 status=0; shift; "$@" || status=$?; test "$status" -eq "$want"; }
for light in both diffuse; do
  check "reference render exit 0 ($light)" timeout 120 "$bin/dpview" --headless --store "$tmp/s.dps" --size 160x120 \
    --shading reference --light "$light" --out "$tmp/reference_$light.png" --normals-out "$tmp/reference.pfm"
  # dp paths accepted (0); the mutation check: the same acceptance rejects (1) every splat on the same samples.
  for case in dp:0 dp-analytic:0 ellipse:1 rect:1 square:1; do
    shading=${case%:*} want=${case#*:}
    what=$([ "$want" = 0 ] && echo "accepted" || echo "rejected (mutation)")
    check "$shading render ($light)" render_against_reference "$shading" "$light"
    check "$shading picture $what ($light, interior $(json_field "$tmp/${shading}_$light.json" psnr_interior) dB)" \
      verdict_is "$want" dp_picture_verdict "$light" "$tmp/${shading}_$light.json"
    check "$shading normals $what (mean $(json_field "$tmp/$shading.n.json" mean_degrees) degrees)" \
      verdict_is "$want" dp_normals_verdict "$tmp/$shading.n.json"
  done
done
expect_fail "missing image: exit 1, named" 1 "missing.png" "$bin/dpcompare" "$tmp/dp.png" "$tmp/missing.png"

# A model 1e6 from the world origin: dpbuild gives it a store origin beside
# it, dpinfo prints it, and dpview, given the world camera that sees it as
# the unmoved sphere is seen, draws the same picture (the renderer only sees
# positions relative to the origin; in world floats they would round to 0.06).
awk 'NF == 3 { printf "%.17g %.17g %.17g\n", $1 + 1e6, $2, $3; next } { print }' \
  "$(dirname "$0")/../../data/models/sphere8_generated.bpt" > "$tmp/far.bpt"
timeout 120 "$bin/dpbuild" "$tmp/far.bpt" -o "$tmp/far.dps" --grid 20 --no-simplify -q
check "far store built" test -s "$tmp/far.dps"
timeout 120 "$bin/dpinfo" "$tmp/far.dps" --json > "$tmp/far.json"
check "dpinfo reports the origin" grep -q '"origin":\[1000000.0,0.0,0.0\]' "$tmp/far.json"
check "dpinfo prints the origin" bash -c "timeout 60 '$bin/dpinfo' '$tmp/far.dps' | grep -q 'origin 1000000, 0, 0'"
for shading in dp reference; do
  timeout 120 "$bin/dpview" --headless --store "$tmp/s.dps" --model sphere8 --shading $shading --size 160x120 \
    --eye 3,-4,2 --target 0.1,0,0 --out "$tmp/near_$shading.png"
  timeout 120 "$bin/dpview" --headless --store "$tmp/far.dps" --model "$tmp/far.bpt" --shading $shading --size 160x120 \
    --eye 1000003,-4,2 --target 1000000.1,0,0 --out "$tmp/far_$shading.png"
  timeout 120 "$bin/dpcompare" "$tmp/far_$shading.png" "$tmp/near_$shading.png" --json > "$tmp/far_cmp.json"
  # The origin keeps the far model's float coordinates as small as the near one's: the same pixels
  # (dpcompare's PSNR above 140 dB and max_abs_interior 0 mean identical).
  check "far $shading render equals the near one" \
    awk -v q="$(json_field "$tmp/far_cmp.json" psnr_foreground)" -v m="$(json_field "$tmp/far_cmp.json" max_abs_interior)" \
    'BEGIN { exit !(q > 140 && m == 0) }'
done

echo "dpview/dpcompare: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
