#!/usr/bin/env bash
# End-to-end behaviour of dpbuild and dpinfo through their real binaries.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

# Help and usage errors.
expect_help "dpbuild --help" --epsilon "$bin/dpbuild" --help
expect_help "dpinfo --help" --verify "$bin/dpinfo" --help
expect_fail "dpbuild without args: usage error" 106 "MODEL is required" "$bin/dpbuild"

# The teapot at the paper's sampling density.
timeout 120 "$bin/dpbuild" teapot -o "$tmp/teapot.dps" --grid 70 --no-simplify --codec raw --json -q > "$tmp/build.json"
check "dpbuild exit 0" test $? -eq 0
check "156800 DPs" test "$(json_field "$tmp/build.json" dps)" = 156800
check "32 patches" test "$(json_field "$tmp/build.json" patches)" = 32
check "32 chunks" test "$(json_field "$tmp/build.json" chunks)" = 32
check "bytes = file size" test "$(json_field "$tmp/build.json" bytes)" = "$(stat -c %s "$tmp/teapot.dps")"
check "no temporaries left" test "$(ls -A "$tmp")" = "$(printf 'build.json\nteapot.dps')"

timeout 120 "$bin/dpinfo" "$tmp/teapot.dps" --json --verify > "$tmp/info.json"
check "dpinfo --verify exit 0" test $? -eq 0
check "dpinfo dps" test "$(json_field "$tmp/info.json" dps)" = 156800
check "dpinfo raw_bytes" test "$(json_field "$tmp/info.json" raw_bytes)" = $((156800 * 62))
check "dpinfo nonfinite 0" test "$(json_field "$tmp/info.json" nonfinite)" = 0
check "dpinfo codec raw" test "$(json_field "$tmp/info.json" codec)" = '"raw"'

# Simplified by default: fewer DPs than the paper's 25,713 and no holes against the true surface.
timeout 120 "$bin/dpbuild" teapot -o "$tmp/simple.dps" --json -q > "$tmp/simple.json"
check "simplified build exit 0" test $? -eq 0
check "sampled_dps 156800" test "$(json_field "$tmp/simple.json" sampled_dps)" = 156800
check "simplified below the paper's count" test "$(json_field "$tmp/simple.json" dps)" -lt 25713
timeout 120 "$bin/dpinfo" "$tmp/simple.dps" --holes teapot --json > "$tmp/holes.json"
check "dpinfo --holes exit 0" test $? -eq 0
check "simplified holes_fraction 0" test "$(json_field "$tmp/holes.json" holes_fraction)" = 0.0
timeout 120 "$bin/dpinfo" "$tmp/teapot.dps" --holes teapot --holes-grid 211 --json > "$tmp/holes_full.json"
check "unsimplified holes_fraction 0" test "$(json_field "$tmp/holes_full.json" holes_fraction)" = 0.0

# Damage one payload byte of chunk 5: --verify fails and names the chunk.
offset=$((256 + 32 * 96 + 5 * 4900 * 62 + 1000))
cp "$tmp/teapot.dps" "$tmp/bad.dps"
printf '\xff' | dd of="$tmp/bad.dps" bs=1 seek=$offset conv=notrunc status=none
expect_fail "damaged store: exit 2, chunk named" 2 "chunk 5 \(patch 5\): payload checksum mismatch" \
  "$bin/dpinfo" "$tmp/bad.dps" --verify

# Truncated store.
head -c 5000 "$tmp/teapot.dps" > "$tmp/short.dps"
expect_fail "truncated store: exit 1, named" 1 "truncated: .*short.dps: chunk 0: .* runs past the end of the file" \
  "$bin/dpinfo" "$tmp/short.dps"

# A failed build leaves the previous store intact.
cp "$tmp/teapot.dps" "$tmp/keep.dps"
before=$(sha256sum < "$tmp/keep.dps")
printf '1\n3 3\n0 0 0\n' > "$tmp/broken.bpt"
timeout 60 "$bin/dpbuild" "$tmp/broken.bpt" -o "$tmp/keep.dps" -q 2> "$tmp/err.txt"
check "malformed model exit 1" test $? -eq 1
check "malformed model: one line naming file and line" \
  bash -c "test \$(wc -l < '$tmp/err.txt') -eq 1 && grep -q 'broken.bpt:3: unexpected end of file' '$tmp/err.txt'"
check "previous store intact" test "$(sha256sum < "$tmp/keep.dps")" = "$before"

printf '1\n1 1\n0 0 0\n0 1 0\n1 0 nan\n1 1 1\n' > "$tmp/nan.bpt"
expect_fail "NaN model: exit 1, file and line named" 1 "nan.bpt:5: .*not a finite number" \
  "$bin/dpbuild" "$tmp/nan.bpt" -o "$tmp/nan.dps" -q
check "NaN model: no store" test ! -e "$tmp/nan.dps"

expect_fail "unknown model: exit 1, built-ins listed" 1 "no-such-model.*teapot" "$bin/dpbuild" no-such-model -o "$tmp/x.dps" -q

# The default codec is dpq; every codec's store compares against raw within the dpq bounds.
timeout 120 "$bin/dpbuild" teapot -o "$tmp/t20raw.dps" --grid 20 --no-simplify --codec raw -q
timeout 120 "$bin/dpbuild" teapot -o "$tmp/t20.dps" --grid 20 --no-simplify -q
check "default codec dpq" bash -c "timeout 60 '$bin/dpinfo' '$tmp/t20.dps' --json | grep -q '\"codec\":\"dpq\"'"
for c in dpq dpq-fast draco meshopt; do
  timeout 120 "$bin/dpbuild" teapot -o "$tmp/t20$c.dps" --grid 20 --no-simplify --codec $c -q
  timeout 120 "$bin/dpinfo" "$tmp/t20raw.dps" --compare "$tmp/t20$c.dps" --json > "$tmp/cmp.json"
  check "$c compare exit 0" test $? -eq 0
  check "$c position bound" awk "BEGIN{exit !($(json_field "$tmp/cmp.json" max_position_error) <= 1e-5)}"
  check "$c frame bound" awk "BEGIN{exit !($(json_field "$tmp/cmp.json" max_frame_degrees) <= 0.25)}"
  check "$c curvature bound" awk "BEGIN{exit !($(json_field "$tmp/cmp.json" max_curvature_relative) <= 0.01)}"
  check "$c colours exact" test "$(json_field "$tmp/cmp.json" colour_mismatches)" = 0
  check "$c all matched" test "$(json_field "$tmp/cmp.json" unmatched)" = 0
done
# dpq-fast: the same quantization (the very DPs of dpq), at most 1.25 x its bytes.
timeout 120 "$bin/dpinfo" "$tmp/t20dpq.dps" --compare "$tmp/t20dpq-fast.dps" --json > "$tmp/cmpfast.json"
check "dpq-fast decodes to dpq's DPs" test "$(json_field "$tmp/cmpfast.json" max_position_error)" = 0.0
check "dpq-fast codec named" bash -c "timeout 60 '$bin/dpinfo' '$tmp/t20dpq-fast.dps' --json | grep -q '\"codec\":\"dpq-fast\"'"
check "dpq-fast at most 1.25 x dpq" test $(stat -c %s "$tmp/t20dpq-fast.dps") -le $(($(stat -c %s "$tmp/t20dpq.dps") * 5 / 4))
check "dpq smaller than a tenth of raw" test $(stat -c %s "$tmp/t20dpq.dps") -lt $(($(stat -c %s "$tmp/t20raw.dps") / 10))
expect_fail "unknown codec: exit 1, named" 1 "unknown_codec: unknown codec 'zip'" "$bin/dpbuild" teapot -o "$tmp/x.dps" --codec zip -q
timeout 120 "$bin/dpbuild" teapot -o "$tmp/warp.dps" --grid 8 --warp 7 -q
timeout 120 "$bin/dpbuild" teapot -o "$tmp/plain8.dps" --grid 8 -q
check "warped teapot verifies" bash -c "timeout 60 '$bin/dpinfo' '$tmp/warp.dps' --verify > /dev/null"
check "warped teapot named" bash -c "timeout 60 '$bin/dpinfo' '$tmp/warp.dps' --json | grep -q teapot_warp7"
check "warp moves the model" bash -c "test \"\$(timeout 60 '$bin/dpinfo' '$tmp/warp.dps' --json | grep -o 'bounds_min[^]]*')\" != \"\$(timeout 60 '$bin/dpinfo' '$tmp/plain8.dps' --json | grep -o 'bounds_min[^]]*')\""
# A store compared with one of other DPs is refused.
expect_fail "compare mismatched stores: exit 1, named" 1 "do not hold the same chunks \(32 / 32 chunks, 12800 / 495 DPs\)" \
  "$bin/dpinfo" "$tmp/t20raw.dps" --compare "$tmp/warp.dps"

# Every built-in model builds and verifies.
for m in teapot sphere8 geomdl_surface01; do
  check "build $m" timeout 120 "$bin/dpbuild" "$m" -o "$tmp/$m.dps" --grid 16 -q
  check "verify $m" bash -c "timeout 60 '$bin/dpinfo' '$tmp/$m.dps' --verify > /dev/null"
done

# --check: finite differences agree, frames orthonormal, no holes; and the report is in the JSON.
timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/check.dps" --grid 20 --check --json -q > "$tmp/check.json" 2> "$tmp/check.err"
check "dpbuild --check exit 0" test $? -eq 0
check "--check reports on stderr" grep -q "worst curvature error" "$tmp/check.err"
check "--check holes fraction 0" test "$(json_field "$tmp/check.json" holes_fraction)" = 0.0
check "--check curvature error below 1e-4" \
  awk -v e="$(json_field "$tmp/check.json" worst_curvature_error)" 'BEGIN { exit !(e < 1e-4) }'
check "--check orthonormality below 1e-6" \
  awk -v e="$(json_field "$tmp/check.json" worst_orthonormality_error)" 'BEGIN { exit !(e < 1e-6) }'
# Too few DPs for the surface (delta far below the spacing): holes are found and the exit status says so.
timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/check2.dps" --grid 6 --delta 0.01 --no-simplify --check -q 2> "$tmp/check2.err"
check "--check with holes exits 3" test $? -eq 3

echo "$pass passed, $failures failed"
test "$failures" -eq 0
