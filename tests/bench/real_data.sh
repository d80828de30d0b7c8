#!/usr/bin/env bash
# dpbuild on real scans from Debian's libcgal-demo (fetched with apt-get
# download into BUILD/cgal-demo, never committed: the data carries no licence
# of its own): bunny00.off (mesh), kitten.xyz (cloud with normals), hippo1.ply
# (binary PLY cloud) and urban.las (airborne lidar, LAS 1.2 format 3, from
# examples.tar.gz). One row per model in BUILD/real_data.txt: points in, DPs
# out, bytes per DP, estimator radius and noise, seconds. Exit 77 (skipped)
# when the package cannot be fetched.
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
  timeout 300 "$bin/dpbuild" "$path" -o "$build/real_$name.dps" --json -q > "$build/real_$name.json"
  check "$name: dpbuild exit 0" test $? -eq 0
  check "$name: one DP per point ($want)" test "$(json_field "$build/real_$name.json" dps)" = "$want"
  check "$name: no fallback frames" grep -q '"fallbacks":0,' "$build/real_$name.json"
  timeout 120 "$bin/dpinfo" "$build/real_$name.dps" --json --verify > "$build/real_$name.info.json"
  check "$name: store verifies" test $? -eq 0
  check "$name: no non-finite DP" test "$(json_field "$build/real_$name.info.json" nonfinite)" = 0
  python3 - "$build/real_$name.json" >> "$rows" << 'PY'
import json, sys
j = json.load(open(sys.argv[1])); e = j["estimator"]
print("%-10s %-6s %8d %8d %8.2f %10.2f %12.3f %8.2f" % (j["model"], j["kind"], j["points"], j["dps"], j["bytes_per_dp"],
      e["radius_spacings"], e["noise"] / e["spacing"], j["seconds"]))
PY
done
cat "$rows"
echo "real data: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
