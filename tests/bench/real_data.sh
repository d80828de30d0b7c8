#!/usr/bin/env bash
# dpbuild on real scans from Debian's libcgal-demo (fetched with apt-get
# download into BUILD/cgal-demo, never committed: the data carries no licence
# of its own): bunny00.off (mesh), kitten.xyz (cloud with normals), hippo1.ply
# (binary PLY cloud) and urban.las (airborne lidar, LAS 1.2 format 3, from
# examples.tar.gz), each simplified against the input and checked (--check:
# no witness uncovered, no NaN/Inf), the estimator's settings in the store's
# note. bunny00 must keep at most a quarter of its vertices as DPs and reach
# 28 dB foreground PSNR against the mesh's reference render in three views
# (the issue's bound; skipped without the client).
# One row per model in BUILD/real_data.txt: points in, DPs out, bytes per DP,
# estimator radius and noise, seconds. Exit 77 (skipped) when the package
# cannot be fetched.
#   real_data.sh BUILD_DIR
set -u
build=$1
bin=$build/bin
data=$build/cgal-demo
. "$(dirname "$0")/../lib/check.sh"

fetch() {
  [ -f "$data/data/meshes/bunny00.off" ] && [ -f "$data/data/urban.las" ] && return 0
  mkdir -p "$data" && cd "$data" || return 1
  timeout 120 apt-get download libcgal-demo > fetch.log 2>&1 || return 1
  dpkg-deb -x libcgal-demo_*.deb pkg && tar xzf pkg/usr/share/doc/libcgal-demo/data.tar.gz \
    data/meshes/bunny00.off data/points_3/kitten.xyz data/points_3/hippo1.ply || return 1
  tar xzf pkg/usr/share/doc/libcgal-demo/examples.tar.gz examples/Point_set_processing_3/data/urban.las &&
    mv examples/Point_set_processing_3/data/urban.las data/urban.las && rm -rf examples || return 1
  rm -rf pkg libcgal-demo_*.deb
  cd - > /dev/null
}
if ! fetch; then
  echo "real data: libcgal-demo could not be fetched (offline?); skipped"
  exit 77
fi

rows=$build/real_data.txt
printf '%-10s %-6s %8s %8s %8s %10s %12s %8s\n' model kind points dps B/DP radius_sp noise/spacing seconds > "$rows"
for f in meshes/bunny00.off:37706 points_3/kitten.xyz:5210 points_3/hippo1.ply:6104 urban.las:13511; do
  path=$data/data/${f%%:*}
  want=${f##*:}
  name=$(basename "$path")
  timeout 300 "$bin/dpbuild" "$path" -o "$build/real_$name.dps" --check --json -q > "$build/real_$name.json"
  check "$name: dpbuild --check exit 0 (no witness uncovered, no NaN/Inf)" test $? -eq 0
  check "$name: $want points read" test "$(json_field "$build/real_$name.json" points)" = "$want"
  check "$name: simplified, every witness covered" test "$(json_field "$build/real_$name.json" holes_uncovered)" = 0
  check "$name: no fallback frames" grep -q '"fallbacks":0,' "$build/real_$name.json"
  timeout 120 "$bin/dpinfo" "$build/real_$name.dps" --json --verify > "$build/real_$name.info.json"
  check "$name: store verifies" test $? -eq 0
  check "$name: no non-finite DP" test "$(json_field "$build/real_$name.info.json" nonfinite)" = 0
  check "$name: the estimator's settings in the store's note" grep -q '"note":{"estimator":{.*"radius_spacings"' "$build/real_$name.info.json"
  python3 - "$build/real_$name.json" >> "$rows" << 'PY'
import json, sys
j = json.load(open(sys.argv[1])); e = j["estimator"]
print("%-10s %-6s %8d %8d %8.2f %10.2f %12.3f %8.2f" % (j["model"], j["kind"], j["points"], j["dps"], j["bytes_per_dp"],
      e["radius_spacings"], e["noise"] / e["spacing"], j["seconds"]))
PY
done
cat "$rows"

# bunny00: the dp path against the mesh's own reference render.
bunny=$build/real_bunny00.off
check "bunny00: at least 4x fewer DPs than vertices" test "$(json_field "$bunny.json" dps)" -le $((37706 / 4))
if [ -x "$bin/dpview" ] && [ -x "$bin/dpcompare" ]; then
  for view in front three-quarter top; do
    timeout 300 "$bin/dpview" --store "$bunny.dps" --up y --view $view --headless --out "$build/real_bunny_dp_$view.png" > /dev/null 2>&1 &&
      timeout 300 "$bin/dpview" --store "$bunny.dps" --model "$data/data/meshes/bunny00.off" --shading reference --up y \
        --view $view --headless --out "$build/real_bunny_ref_$view.png" > /dev/null 2>&1
    check "bunny00 $view: rendered" test $? -eq 0
    "$bin/dpcompare" "$build/real_bunny_dp_$view.png" "$build/real_bunny_ref_$view.png" --json > "$build/real_bunny_$view.json"
    psnr=$(json_number "$build/real_bunny_$view.json" psnr_foreground)
    holes=$(json_number "$build/real_bunny_$view.json" holes)
    echo "bunny00 $view: foreground PSNR $psnr dB, interior $(json_number "$build/real_bunny_$view.json" psnr_interior) dB, hole pixels $holes"
    check "bunny00 $view: foreground PSNR >= 28 dB" awk -v p="$psnr" 'BEGIN { exit !(p >= 28) }'
    # Coverage holes are checked above (no witness uncovered); in the picture the
    # front view loses one pixel (1.5e-5 of the foreground) on the contour where the
    # closed mesh's rounded bottom turns away, a DP's quadric ending within its height
    # bound inside the silhouette: a few such pixels pass, a gap in the surface would not.
    check "bunny00 $view: hole pixels at most 1e-4 of the foreground" awk -v h="$holes" 'BEGIN { exit !(h <= 1e-4) }'
    check "bunny00 $view: no hole pixel 3 px or more inside the silhouette" \
      test "$(json_number "$build/real_bunny_$view.json" interior_hole_pixels)" -eq 0
  done
else
  echo "bunny00: no client built (dpview, dpcompare); the PSNR bound is not checked"
fi
echo "real data: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
