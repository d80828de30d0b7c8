#!/usr/bin/env bash
# dpview --connect through the real binaries on loopback: the streamed picture
# equals, pixel for pixel, the picture dpview --store draws from the same store
# with the same camera (both frame the camera on the store header's bounds and
# hold the same decoded chunks, drawn in chunk id order, so nothing may differ);
# a throttled stream fills in over several frames; failures are named.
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
size=320x240

mkdir -p "$tmp/root"
# One level, one chunk per patch: the progression below counts the chunks a frame adds (cuts: stream.cut).
timeout 120 "$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 30 --levels 1 -q
chunks=$(timeout 60 "$bin/dpinfo" "$tmp/root/teapot.dps" --json | json_field /dev/stdin chunks)
check "dpserve starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/root" --idle-timeout 10

check "dpview --connect exit 0" timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless \
  --size $size --out "$tmp/streamed.png" --stats "$tmp/streamed.json" --timeout 30
check "dpview --store exit 0" timeout 60 "$bin/dpview" --store "$tmp/root/teapot.dps" --headless --size $size \
  --out "$tmp/local.png"
timeout 120 "$bin/dpcompare" "$tmp/streamed.png" "$tmp/local.png" --json > "$tmp/cmp.json"
# dpcompare reports a high finite PSNR (above 140 dB) for identical pixels, and max_abs_interior 0.
check "streamed equals local: psnr $(json_field "$tmp/cmp.json" psnr_foreground)" \
  awk -v q="$(json_field "$tmp/cmp.json" psnr_foreground)" 'BEGIN { exit !(q > 140) }'
check "streamed equals local: max_abs_interior 0" test "$(json_field "$tmp/cmp.json" max_abs_interior)" = 0
check "streamed equals local: same PNG bytes" cmp -s "$tmp/streamed.png" "$tmp/local.png"
check "stats: complete" test "$(json_field "$tmp/streamed.json" state)" = '"complete"'
check "stats: every chunk held" test "$(json_field "$tmp/streamed.json" chunks)" = "$chunks"
check "stats: bytes received" test "$(json_field "$tmp/streamed.json" bytes_received)" -gt 0
check "stats: per-frame records" grep -q '"stream_frames"' "$tmp/streamed.json"
check "stats: time to complete" awk -v t="$(json_field "$tmp/streamed.json" seconds_to_complete)" 'BEGIN { exit !(t > 0) }'

# Four chunks a frame: the picture fills in over at least ceil(chunks / 4) frames (more when the
# network is behind the render loop; the first frame, which sends the View, holds none), each written.
check "progressive exit 0" timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless \
  --size $size --chunks-per-frame 4 --progress-dir "$tmp/progress" --stats "$tmp/progress.json" --timeout 30
frames=$(ls "$tmp/progress"/frame_*.png 2>/dev/null | wc -l)
held=$(sed -n '/"stream_frames"/,$p' "$tmp/progress.json" | grep -o '"chunks": [0-9]*' | grep -o '[0-9]*$' | tr '\n' ' ')
check "progressive: $frames frames for $chunks chunks" test "$frames" -ge $(((chunks + 3) / 4))
check "progressive: one stats record per frame" test "$(echo $held | wc -w)" -eq "$frames"
check "progressive: at most 4 chunks added a frame, all at the end ($held)" \
  awk -v h="$held" -v n="$chunks" 'BEGIN { k = split(h, a, " "); p = 0
    for (i = 1; i <= k; ++i) { if (a[i] < p || a[i] - p > 4) exit 1; p = a[i] }
    exit !(p == n) }'

check "progressive: strip written" test -s "$tmp/progress/strip.png"
check "progressive: some frame holds part of the model, neither none nor all ($held)" \
  awk -v h="$held" -v n="$chunks" 'BEGIN { k = split(h, a, " "); for (i = 1; i <= k; ++i) if (a[i] > 0 && a[i] < n) exit 0; exit 1 }'
cmp -s "$tmp/progress/frame_$(printf %04d $((frames - 1))).png" "$tmp/local.png"
check "progressive: last frame equals local" test $? -eq 0

# Failures are named, not hangs.
timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model kettle --headless --out "$tmp/x.png" 2> "$tmp/err.txt"
check "unknown model exit 1" test $? -eq 1
check "unknown model named" grep -q "cannot stream 'kettle'" "$tmp/err.txt"
check "SIGTERM exits 0" stop_server TERM
timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --headless --out "$tmp/x.png" 2> "$tmp/err.txt"
check "no server exit 1" test $? -eq 1
check "no server named" grep -q "cannot stream 'teapot' from 127.0.0.1:$port" "$tmp/err.txt"
timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model teapot --reconnect --timeout 1 --headless \
  --out "$tmp/x.png" 2> "$tmp/err.txt"
check "reconnect to no server gives up at the timeout" test $? -eq 1
check "timeout named" grep -q "no answer from" "$tmp/err.txt"
expect_fail "bad endpoint: exit 1, named" 1 "--connect must be HOST:PORT, got 'nowhere'" \
  "$bin/dpview" --connect nowhere --model teapot --headless --out "$tmp/x.png"

echo "dpview --connect: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
