#!/usr/bin/env bash
# dpview --up: the teapot turned y-up ((x, y, z) -> (x, z, -y), exact in
# floating point), sampled unsimplified and viewed with --up y, looks as the z-up teapot does with
# the default --up z, from every named view; viewed as if z were up it does not.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"
models=$(dirname "$0")/../../data/models

awk 'NF == 3 { print $1, $3, -$2; next } { print }' "$models/teapot.bpt" > "$tmp/yup.bpt"
timeout 120 "$bin/dpbuild" "$models/teapot.bpt" -o "$tmp/zup.dps" --grid 30 --no-simplify -q
timeout 120 "$bin/dpbuild" "$tmp/yup.bpt" -o "$tmp/yup.dps" --grid 30 --no-simplify -q
render() { timeout 60 "$bin/dpview" --store "$1" --headless --size 320x240 --view "$2" --out "$3" "${@:4}"; }
psnr() { timeout 60 "$bin/dpcompare" "$1" "$2" --json | json_field /dev/stdin psnr_foreground; }
for view in front top three-quarter; do
  render "$tmp/zup.dps" $view "$tmp/z_$view.png"
  render "$tmp/yup.dps" $view "$tmp/y_$view.png" --up y
  render "$tmp/yup.dps" $view "$tmp/wrong_$view.png"
  same=$(psnr "$tmp/y_$view.png" "$tmp/z_$view.png")
  wrong=$(psnr "$tmp/wrong_$view.png" "$tmp/z_$view.png")
  # Unsimplified, the two models' DPs differ by rounding only (sums taken in another order):
  # 67.4 / 85.1 / 84.1 dB measured over the three views. (Simplified, rounding breaks the pruning's ties another
  # way and the DP sets differ.) A wrong up axis shows the teapot from another side.
  check "$view: y-up with --up y matches z-up (foreground PSNR $same dB > 60)" awk -v q="$same" 'BEGIN { exit !(q > 60) }'
  check "$view: y-up seen as z-up does not ($wrong dB < 25)" awk -v q="$wrong" 'BEGIN { exit !(q < 25) }'
done
expect_fail "--up w refused" 1 "--up must be x, y, z or three finite numbers" \
  "$bin/dpview" --store "$tmp/zup.dps" --headless --out "$tmp/x.png" --up w

echo "dpview --up: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
