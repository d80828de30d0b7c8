#!/usr/bin/env bash
# dpbuild on meshes and point clouds through the real binary: an OFF mesh and
# an XYZ cloud (a latitude-longitude sphere, written here) and the same mesh
# as OBJ polygons; simplified and checked against the input, the estimator's
# settings in --json and the store's note, a readable store, clear refusals.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

# A latitude-longitude sphere of radius 2: 40 x 80 vertices plus the poles.
awk 'BEGIN {
  pi = 3.14159265358979; nt = 40; np = 80; r = 2;
  nv = nt * np + 2; nf = 2 * nt * np;
  print "OFF"; print nv, nf, 0;
  for (i = 0; i < nt; i++) for (j = 0; j < np; j++) {
    t = pi * (i + 1) / (nt + 1); p = 2 * pi * j / np;
    print r * sin(t) * cos(p), r * sin(t) * sin(p), r * cos(t);
  }
  print 0, 0, r; print 0, 0, -r;
  for (i = 0; i + 1 < nt; i++) for (j = 0; j < np; j++) {
    a = i * np + j; b = i * np + (j + 1) % np; c = (i + 1) * np + (j + 1) % np; d = (i + 1) * np + j;
    print 3, a, d, c; print 3, a, c, b;
  }
  for (j = 0; j < np; j++) { print 3, nt * np, j, (j + 1) % np; print 3, nt * np + 1, (nt - 1) * np + (j + 1) % np, (nt - 1) * np + j; }
}' > "$tmp/sphere.off"
awk 'NR > 2 && NF == 3 { print }' "$tmp/sphere.off" > "$tmp/sphere.xyz"

timeout 120 "$bin/dpbuild" "$tmp/sphere.off" -o "$tmp/mesh.dps" --json -q --check > "$tmp/mesh.json"
check "OFF mesh build --check exit 0 (every witness covered)" test $? -eq 0
dps=$(json_field "$tmp/mesh.json" dps)
check "simplified: fewer than half the 3202 vertices kept" test "$dps" -lt 1601
check "simplified, said so" test "$(json_field "$tmp/mesh.json" simplified)" = true
check "kind mesh" test "$(json_field "$tmp/mesh.json" kind)" = '"mesh"'
check "no witness uncovered" test "$(json_field "$tmp/mesh.json" holes_uncovered)" = 0
check "estimator settings in --json" grep -q '"estimator":{"degree":2,.*"orientation":"mesh winding"' "$tmp/mesh.json"
# Levels of detail (the default; nodes of 128 DPs so this small mesh gets several):
# every level covers every witness, --levels 1 writes one.
timeout 120 "$bin/dpbuild" "$tmp/sphere.off" -o "$tmp/mesh_h.dps" --json -q --check --node-dps 128 > "$tmp/mesh_h.json"
check "hierarchy build --check exit 0 (every level covers every witness)" test $? -eq 0
check "hierarchy: 3 levels or more" python3 -c 'import json, sys; j = json.load(open(sys.argv[1]))
sys.exit(not (len(j["levels"]) >= 3 and len(j["holes_levels"]) == len(j["levels"])
              and all(l["uncovered"] == 0 for l in j["holes_levels"]) and j["levels"][-1] == j["dps"]))' "$tmp/mesh_h.json"
timeout 60 "$bin/dpinfo" "$tmp/mesh_h.dps" --json > "$tmp/info_h.json"
check "hierarchy: dpinfo reads as many levels" python3 -c 'import json, sys
sys.exit(json.load(open(sys.argv[1]))["level_count"] != len(json.load(open(sys.argv[2]))["levels"]))' "$tmp/info_h.json" "$tmp/mesh_h.json"
timeout 120 "$bin/dpbuild" "$tmp/sphere.off" -o "$tmp/mesh_1.dps" --json -q --levels 1 > "$tmp/mesh_1.json"
check "--levels 1: one level" python3 -c 'import json, sys; sys.exit(len(json.load(open(sys.argv[1]))["levels"]) != 1)' "$tmp/mesh_1.json"
timeout 120 "$bin/dpinfo" "$tmp/mesh.dps" --json --verify > "$tmp/info.json"
check "dpinfo --verify exit 0" test $? -eq 0
check "dpinfo nonfinite 0" test "$(json_field "$tmp/info.json" nonfinite)" = 0
check "dpinfo dps as built" test "$(json_field "$tmp/info.json" dps)" = "$dps"
check "the estimator's settings in the store's note" grep -q '"note":{"estimator":{"degree":2,.*"radius_spacings"' "$tmp/info.json"
timeout 120 "$bin/dpbuild" "$tmp/sphere.off" -o "$tmp/all.dps" --json -q --no-simplify > "$tmp/all.json"
check "--no-simplify: one DP per vertex" test "$(json_field "$tmp/all.json" dps)" = 3202

# The same mesh as OBJ polygons (1-based, v//vn corners, a comment and a group): the same DPs.
awk 'NR == 2 { nv = $1; next } NR > 2 && NR <= nv + 2 { print "v", $0; next }
     NR > nv + 2 { print "f " $2 + 1 "//1 " $3 + 1 "//1 " $4 + 1 "//1" }
     NR == 1 { print "# sphere\nvn 0 0 1\ng s" }' "$tmp/sphere.off" > "$tmp/sphere.obj"
timeout 120 "$bin/dpbuild" "$tmp/sphere.obj" -o "$tmp/obj.dps" --json -q > "$tmp/obj.json"
check "OBJ mesh build exit 0" test $? -eq 0
check "OBJ read as a mesh" test "$(json_field "$tmp/obj.json" kind)" = '"mesh"'
check "OBJ gives the OFF's DP count" test "$(json_field "$tmp/obj.json" dps)" = "$dps"

timeout 120 "$bin/dpbuild" "$tmp/sphere.xyz" -o "$tmp/cloud.dps" --json -q --radius 0.5 --jet-degree 3 > "$tmp/cloud.json"
check "XYZ cloud build exit 0" test $? -eq 0
check "kind cloud" test "$(json_field "$tmp/cloud.json" kind)" = '"cloud"'
check "the radius asked for is used" grep -q '"radius":0.5,' "$tmp/cloud.json"
check "degree 3 used" grep -q '"estimator":{"degree":3,' "$tmp/cloud.json"
check "cloud normals propagated" grep -q '"propagated_normals":true' "$tmp/cloud.json"

printf 'ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1\n' > "$tmp/bad.ply"
expect_fail "malformed PLY names file and line" 1 "bad.ply:9: too few values" "$bin/dpbuild" "$tmp/bad.ply" -o "$tmp/bad.dps" -q
check "no store written for a bad input" test ! -e "$tmp/bad.dps"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n' > "$tmp/bad.obj"
expect_fail "OBJ face index out of range names file and line" 1 "bad.obj:4: vertex index 3 outside 0..2" "$bin/dpbuild" "$tmp/bad.obj" -o "$tmp/bad.dps" -q

echo "mesh tools: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
