# Sourced by the tests that open real windows.
# start_xvfb DIR LIFETIME: an Xvfb on a display it picks itself (-displayfd),
#   killed by timeout after LIFETIME seconds even if the test is; sets xvfb_pid and
#   xvfb_display (":N"); its log is DIR/xvfb.log. Returns 1 when no display came
#   within 10 s.
# stop_xvfb: stops it (safe to call twice, and from an exit trap).
xvfb_pid=
xvfb_display=
start_xvfb() {
  local dir=$1 lifetime=$2
  rm -f "$dir/display"
  exec 3> "$dir/display"
  timeout -s KILL "$lifetime" Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp > "$dir/xvfb.log" 2>&1 &
  xvfb_pid=$!
  exec 3>&-
  for _ in $(seq 1 100); do [ -s "$dir/display" ] && break; sleep 0.1; done
  [ -s "$dir/display" ] || return 1
  xvfb_display=:$(head -n 1 "$dir/display")
}
stop_xvfb() {
  [ -n "$xvfb_pid" ] || return 0
  kill "$xvfb_pid" 2> /dev/null && wait "$xvfb_pid" 2> /dev/null
  xvfb_pid=
}
