#!/usr/bin/env bash
# Streaming a hierarchy by its cut, through the real binaries on loopback:
#  - the streamed cut equals the local cut pixel for pixel (dpview --connect
#    against dpview --store at the same --sse), at two thresholds;
#  - through dpserve --rate, no frame after the first whole-model frame has a
#    hole inside the reference silhouette (dpcompare interior_hole_pixels);
#  - under --memory-mb the client never holds more than its budget, evicts,
#    and still ends on the local cut at the threshold it chose;
#  - with small nodes and an orbiting camera it evicts, still within the budget;
#  - a far camera gets the root level's nodes only, a close-up more but not all.
set -u
bin=$1
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
cleanup() {
  stop_server TERM
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../lib/check.sh"
# stop_checked: SIGTERM to the server, which must exit 0; on another status, its log's end.
stop_checked() {
  local status=0
  stop_server TERM || status=$?
  [ "$status" -eq 0 ] && return 0
  echo "dpserve exited $status on SIGTERM; its log ends:"
  tail -n 15 "$tmp/serve.log"
  return 1
}
size=320x240
# jget FILE EXPR: a Python expression over the JSON document j; jtest FILE EXPR: its truth as the exit status.
jget() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
jtest() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$1"; }

mkdir -p "$tmp/root"
check "dpbuild teapot --levels 0" timeout 300 "$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 70 --levels 0 -q
check "dpbuild sphere8 --levels 0" timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/root/sphere8.dps" --grid 10 --levels 0 -q
timeout 60 "$bin/dpinfo" "$tmp/root/teapot.dps" --json > "$tmp/info.json"
check "teapot has levels" test "$(jget "$tmp/info.json" "j['level_count']")" -ge 3
check "dpserve starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/root" --idle-timeout 20

# Streamed cut = local cut, at the default threshold and a coarser one.
for sse in 1 4; do
  check "dpview --connect --sse $sse exit 0" timeout 120 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot \
    --headless --size $size --sse $sse --out "$tmp/s$sse.png" --stats "$tmp/s$sse.json" --timeout 90
  check "dpview --store --sse $sse exit 0" timeout 120 "$bin/dpview" --store "$tmp/root/teapot.dps" --headless \
    --size $size --sse $sse --out "$tmp/l$sse.png"
  check "streamed cut equals local cut at --sse $sse" cmp -s "$tmp/s$sse.png" "$tmp/l$sse.png"
  check "--sse $sse: the cut is complete" test "$(jget "$tmp/s$sse.json" "j['cut_complete']")" = True
done
check "--sse 4 draws another picture than --sse 1" bash -c "! cmp -s '$tmp/l1.png' '$tmp/l4.png'"
s1_dps=$(jget "$tmp/s1.json" "j['cut_dps']") s4_dps=$(jget "$tmp/s4.json" "j['cut_dps']")
check "--sse 4 selects fewer DPs ($s4_dps < $s1_dps)" test "$s4_dps" -lt "$s1_dps"
s1_bytes=$(jget "$tmp/s1.json" "j['bytes_received']") s4_bytes=$(jget "$tmp/s4.json" "j['bytes_received']")
check "--sse 4 receives fewer bytes ($s4_bytes < $s1_bytes)" test "$s4_bytes" -lt "$s1_bytes"
check "stats: worst error reported" jtest "$tmp/s1.json" "j['worst_error_pixels'] >= 0"
check "SIGTERM exits 0" stop_checked

# Through a slow link: coarse first, then sharper, never a hole once whole.
check "dpserve --rate starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/root" --idle-timeout 20 --rate 150000
check "rate-limited stream exit 0" timeout 120 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless \
  --size $size --progress-dir "$tmp/progress" --stats "$tmp/rate.json" --timeout 90
check "reference render exit 0" timeout 120 "$bin/dpview" --store "$tmp/root/teapot.dps" --headless --size $size \
  --shading reference --out "$tmp/reference.png"
first_whole=$(jget "$tmp/rate.json" "[f['whole'] for f in j['stream_frames']].index(True)")
frames=$(jget "$tmp/rate.json" "len(j['stream_frames'])")
check "rate-limited: several frames after the first whole one ($first_whole of $frames)" \
  test $((frames - first_whole)) -ge 3
whole_bytes=$(jget "$tmp/rate.json" "j['stream_frames'][$first_whole]['bytes_received']")
rate_bytes=$(jget "$tmp/rate.json" "j['bytes_received']")
check "rate-limited: whole before everything arrived ($whole_bytes < $rate_bytes bytes)" test "$whole_bytes" -lt "$rate_bytes"
holed=0
for ((k = first_whole; k < frames; ++k)); do
  f=$(printf "%s/progress/frame_%04d.png" "$tmp" $k)
  h=$(timeout 60 "$bin/dpcompare" "$f" "$tmp/reference.png" --margin 2 --json |
      python3 -c "import json,sys; print(json.load(sys.stdin)['interior_hole_pixels'])") || h=missing
  [ "$h" = 0 ] || { echo "frame $k: interior_hole_pixels $h"; holed=$((holed + 1)); }
done
check "rate-limited: no hole inside the silhouette in frames $first_whole..$((frames - 1))" test $holed -eq 0
check "rate-limited: ends on the local cut" cmp -s "$(printf "%s/progress/frame_%04d.png" "$tmp" $((frames - 1)))" "$tmp/l1.png"

# A memory budget: half of it for the cut, so the threshold rises; never over it; the end is the
# local cut at the threshold chosen.
budget_mb=0.6
budget=$(python3 -c "print(int($budget_mb * 1024 * 1024))")
check "--memory-mb exit 0" timeout 120 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless \
  --size $size --memory-mb $budget_mb --out "$tmp/m.png" --stats "$tmp/m.json" --timeout 90
check "--memory-mb: budget reported" test "$(jget "$tmp/m.json" "j['memory_budget_bytes']")" = "$budget"
check "--memory-mb: never held more" jtest "$tmp/m.json" "j['memory_held_max_bytes'] <= $budget"
check "--memory-mb: the cut is complete" test "$(jget "$tmp/m.json" "j['cut_complete']")" = True
m_sse=$(jget "$tmp/m.json" "repr(j['sse_pixels'])")
check "--memory-mb: a coarser threshold than 1 px ($m_sse)" jtest "$tmp/m.json" "j['sse_pixels'] > 1"
check "dpview --store --sse $m_sse exit 0" timeout 120 "$bin/dpview" --store "$tmp/root/teapot.dps" --headless \
  --size $size --sse "$m_sse" --out "$tmp/lm.png"
check "--memory-mb: streamed equals the local cut at $m_sse px" cmp -s "$tmp/m.png" "$tmp/lm.png"
expect_fail "--memory-mb without --connect: exit 1, named" 1 "--memory-mb needs --connect" \
  "$bin/dpview" --store "$tmp/root/teapot.dps" --headless --memory-mb 1 --out "$tmp/x.png"

# Eviction: small nodes and an orbiting camera, so nodes leave the cut while new ones arrive.
mkdir -p "$tmp/small" && cp "$tmp/root/sphere8.dps" "$tmp/small/"
check "dpbuild teapot --node-dps 256" timeout 300 "$bin/dpbuild" teapot -o "$tmp/small/teapot.dps" --grid 70 \
  --levels 0 --node-dps 256 -q
check "SIGTERM exits 0" stop_checked
check "dpserve with the small nodes starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/small" --idle-timeout 20
# Close in front of the spout, turning 15 degrees a frame: the near side's fine nodes change all the time.
budget_mb=0.5
budget=$(python3 -c "print(int($budget_mb * 1024 * 1024))")
check "--memory-mb --orbit exit 0" timeout 180 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless \
  --size $size --memory-mb $budget_mb --eye 0.2,-4.5,2.2 --target 0.2,0,1.5 --orbit 15 --frames 48 \
  --stats "$tmp/orbit.json" --timeout 150
held_max=$(jget "$tmp/orbit.json" "j['memory_held_max_bytes']")
check "--orbit: never held more than the budget ($held_max <= $budget)" test "$held_max" -le "$budget"
check "--orbit: no frame over the budget" jtest "$tmp/orbit.json" "all(f['memory_held_bytes'] <= $budget for f in j['stream_frames'])"
evictions=$(jget "$tmp/orbit.json" "j['evictions']")
check "--orbit: evicted ($evictions nodes)" test "$evictions" -gt 0
check "--orbit: evicted nodes were told to the server" jtest "$tmp/orbit.json" "j['chunks_dropped'] > 0"
check "--orbit: whole in the last frame" jtest "$tmp/orbit.json" "j['stream_frames'][-1]['whole']"

# A far camera: the server sends the root level's nodes only.
for model in sphere8 teapot; do
  timeout 60 "$bin/dpinfo" "$tmp/small/$model.dps" --json > "$tmp/$model.info.json"
  roots=$(jget "$tmp/$model.info.json" "j['levels'][0]['nodes']")
  # The model a few pixels tall: 100 x its framing distance in an 80x60 viewport.
  check "dpfetch far $model exit 0" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" $model --view three-quarter@100 \
    --viewport 80x60 --visible-only --stats "$tmp/far.json" -q
  held=$(jget "$tmp/far.json" "j['chunks_held']")
  check "far $model: the $roots root-level nodes at most, got $held" test "$held" -ge 1 -a "$held" -le "$roots"
done
# ... and a close-up of the small-node teapot more than its root level, and less than all of it.
timeout 60 "$bin/dpinfo" "$tmp/small/teapot.dps" --json > "$tmp/small.info.json"
roots=$(jget "$tmp/small.info.json" "j['levels'][0]['nodes']") all=$(jget "$tmp/small.info.json" "j['chunks']")
check "dpfetch close-up exit 0" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot --view front@0.3 --visible-only \
  --stats "$tmp/close.json" -q
held=$(jget "$tmp/close.json" "j['chunks_held']")
check "close-up: more than the $roots roots, fewer than all $all nodes ($held)" test "$held" -gt "$roots" -a "$held" -lt "$all"
check "server log: sessions ended" grep -q "ended: client bye" "$tmp/serve.log"

echo "dpview cuts: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
