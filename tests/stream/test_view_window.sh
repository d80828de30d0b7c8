#!/usr/bin/env bash
# The windowed viewer as a person uses it: a real GLFW window on an Xvfb this
# test starts (and stops whatever happens), streaming from a real dpserve.
#  - dpview --connect in a window draws the stream, pixel for pixel what the
#    headless client draws from the same bytes with the same camera, for a
#    model the client does not have locally;
#  - keys typed into the window (xdotool) switch the render path and the
#    light: after each key the window's frame equals the headless picture of
#    that path and light, and differs from the frame before it; the
#    reference key does nothing when no reference was asked for;
#  - the title shows bytes received, DPs held, the worst projected error and frames per second.
set -u
bin=$1
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../lib/xvfb.sh"
view_pid=
cleanup() {
  [ -n "$view_pid" ] && kill "$view_pid" 2>/dev/null
  stop_server TERM
  stop_xvfb
  rm -rf "$tmp"
}
trap cleanup EXIT
size=320x240

check "Xvfb started" start_xvfb "$tmp" 300
export DISPLAY=$xvfb_display

# A model only the server has: built from a copy of the teapot under another name, then removed.
mkdir -p "$tmp/root"
sed 's/^teapot$/kettle/' "$(dirname "$0")/../../data/models/teapot.bpt" > "$tmp/kettle.bpt"
timeout 120 "$bin/dpbuild" "$tmp/kettle.bpt" -o "$tmp/root/kettle.dps" --grid 30 -q
rm "$tmp/kettle.bpt"
model=$(timeout 10 "$bin/dpinfo" "$tmp/root/kettle.dps" --json | json_field /dev/stdin model)
check "the store names its model ($model)" test -n "$model"
model=${model//\"/}
check "dpserve starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/root" --idle-timeout 20
connect=(--connect "127.0.0.1:$port" --model "$model" --size $size --timeout 30)

check "window --connect exit 0" timeout 60 "$bin/dpview" "${connect[@]}" --until-complete \
  --out "$tmp/window.png" --stats "$tmp/window.json"
check "headless --connect exit 0" timeout 60 "$bin/dpview" "${connect[@]}" --headless \
  --out "$tmp/headless.png" --stats "$tmp/headless.json"
check "window: dp path drawn" test "$(json_field "$tmp/window.json" path)" = '"dp"'
check "window: chunks drawn $(json_field "$tmp/window.json" chunks_drawn) (headless $(json_field "$tmp/headless.json" chunks_drawn))" \
  test "$(json_field "$tmp/window.json" chunks_drawn)" -gt 0 -a \
  "$(json_field "$tmp/window.json" chunks_drawn)" = "$(json_field "$tmp/headless.json" chunks_drawn)"
check "window: stream complete" test "$(json_field "$tmp/window.json" state)" = '"complete"'
check "window equals headless, byte for byte" cmp -s "$tmp/window.png" "$tmp/headless.png"

# title_has PATTERN: waits (up to 20 s) for the window title to match.
title_has() {
  for _ in $(seq 1 200); do
    title=$(timeout 10 xdotool getwindowname "$wid" 2>/dev/null)
    grep -Eq -- "$1" <<<"$title" && return 0
    sleep 0.1
  done
  echo "title: $title" >&2
  return 1
}
# settled_frame: the newest frame file drawn after the title changed, once a later one exists
# (frames are written in order, so that one is complete).
settled_frame() {
  local n
  n=$(ls "$tmp/progress" | wc -l)
  for _ in $(seq 1 200); do
    [ -e "$tmp/progress/$(printf 'frame_%04d.png' $((n + 1)))" ] && break
    sleep 0.05
  done
  echo "$tmp/progress/$(printf 'frame_%04d.png' "$n")"
}
# press KEY PATH LIGHT: types KEY, waits for the title to show PATH and LIGHT, and checks the
# window's frame equals the headless render of that path and light and differs from the last one.
last=
press() {
  local key=$1 path=$2 light=$3
  timeout 10 xdotool key --window "$wid" "$key"
  check "key $key: title shows $path, $light light" title_has "^dpview: .* - $path, $light light"
  local frame
  frame=$(settled_frame)
  timeout 60 "$bin/dpview" "${connect[@]}" --headless --shading "$path" --light "$light" --out "$tmp/want_$key.png"
  check "key $key: window frame equals headless --shading $path --light $light" cmp -s "$frame" "$tmp/want_$key.png"
  [ -n "$last" ] && check "key $key: the picture changed" bash -c '! cmp -s "$1" "$2"' _ "$frame" "$last"
  cp "$frame" "$tmp/last_$key.png"
  last=$tmp/last_$key.png
}

mkdir -p "$tmp/progress"
timeout -s KILL 120 "$bin/dpview" "${connect[@]}" --progress-dir "$tmp/progress" --stats "$tmp/keys.json" \
  > "$tmp/keys.log" 2>&1 &
view_pid=$!
wid=$(timeout 20 xdotool search --sync --name '^dpview' | head -n 1)
check "window found" test -n "$wid"
# The kettle is a hierarchy (dpbuild's default): the title gives the level of detail reached, the worst
# projected error of the cut drawn in pixels, and the memory held.
check "title: bytes, DPs held, worst error, fps" title_has "KB received, [0-9]+ of [0-9]+ DPs held \(100%\) - worst error [0-9]+\.[0-9]+ px, [0-9.]+ MiB held - dp, both light - [0-9]+ drawn, [0-9.]+ fps"
first=$(settled_frame)
check "first window frame equals headless dp" cmp -s "$first" "$tmp/headless.png"
last=$first
press 3 square both
press l square diffuse
press 5 ellipse diffuse
press 2 dp-analytic diffuse
press l dp-analytic specular
press 1 dp specular
# No reference was asked for, so key 6 is ignored: the l after it leaves dp, both light.
timeout 10 xdotool key --window "$wid" 6 l
check "key 6 without a reference: path stays dp" title_has "^dpview: .* - dp, both light"
timeout 10 xdotool key --window "$wid" Escape
wait "$view_pid"
status=$?
view_pid=
check "Escape: exit 0 (got $status)" test "$status" -eq 0
check "stats after the keys: dp, both" test "$(json_field "$tmp/keys.json" path)$(json_field "$tmp/keys.json" light)" = '"dp""both"'
check "window keys: no error output" test ! -s "$tmp/keys.log"

echo "dpview window: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
