#!/usr/bin/env bash
# Streaming measurements on loopback (not part of ctest: it takes a minute and
# about 2 GB of disk and memory for the large store).
#   tests/bench/stream_measure.sh [BIN_DIR] [LARGE_GRID]
# Prints: time to first chunk and to complete for the teapot (median of 5),
# bytes on the wire against the raw 62-byte DPs, 64-client throughput and the
# server's peak RSS, and the server's peak RSS while serving a large store.
set -euo pipefail
bin=${1:-build/bin}
large_grid=${2:-700}
tmp=$(mktemp -d)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
start_server() { # start_server ARGS...
  "$bin/dpserve" --port 0 "$@" > "$tmp/listening.txt" 2> "$tmp/serve.log" &
  server_pid=$!
  port=
  for _ in $(seq 1 600); do
    port=$(sed -n 's/^listening on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$tmp/listening.txt")
    [ -n "$port" ] && return 0
    sleep 0.1
  done
  echo "dpserve did not start" >&2
  exit 1
}
peak_rss_mib() { awk '/VmHWM/ {printf "%.1f", $2 / 1024}' "/proc/$server_pid/status"; }
stop_server() {
  kill -TERM "$server_pid"
  wait "$server_pid"
  server_pid=
}

mkdir -p "$tmp/root" "$tmp/large"
"$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --levels 1 -q
store_bytes=$(stat -c %s "$tmp/root/teapot.dps")

start_server --root "$tmp/root"
for i in 1 2 3 4 5; do
  "$bin/dpfetch" "127.0.0.1:$port" teapot --stats "$tmp/run$i.json" -q
done
python3 - "$tmp" "$store_bytes" <<'PY'
import json, statistics, sys
runs = [json.load(open(f"{sys.argv[1]}/run{i}.json")) for i in range(1, 6)]
first = statistics.median(r["seconds_to_first_chunk"] for r in runs)
complete = statistics.median(r["seconds_to_complete"] for r in runs)
r = runs[0]
print(f"teapot (grid 70, {r['model_dps']} DPs, {r['chunk_count']} chunks), loopback, median of 5:")
print(f"  time to first chunk  {first * 1000:.1f} ms")
print(f"  time to complete     {complete * 1000:.1f} ms")
print(f"  bytes on the wire    {r['bytes_received']} (store file {sys.argv[2]}, raw 62 B/DP {r['raw_bytes']}):"
      f" {r['wire_over_raw']:.4f} x raw")
PY

"$bin/dpfetch" "127.0.0.1:$port" teapot --view front@0.2 --view back --stats "$tmp/views.json" -q
python3 - "$tmp/views.json" "$store_bytes" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
v = r["views"][0]
print(f"close-up of the front (front@0.2), then the back:")
print(f"  close-up complete    {v['chunks_held']} of {r['chunk_count']} chunks, {v['bytes_received']} bytes"
      f" ({v['bytes_received'] / int(sys.argv[2]):.2f} of the store) in {v['seconds'] * 1000:.1f} ms")
print(f"  then the rest        {r['chunks_held']} chunks, {r['bytes_received']} bytes in total")
PY

"$bin/dpfetch" "127.0.0.1:$port" teapot --clients 64 --stats "$tmp/clients.json" -q --timeout 120
echo "64 concurrent clients:"
echo "  complete             $(field "$tmp/clients.json" clients_complete) of 64"
printf "  aggregate            %.1f MB/s, %.0f chunks/s\n" "$(field "$tmp/clients.json" aggregate_mb_per_s)" \
  "$(field "$tmp/clients.json" chunks_per_s)"
printf "  median / max time    %.3f / %.3f s\n" "$(field "$tmp/clients.json" seconds_to_complete_median)" \
  "$(field "$tmp/clients.json" seconds_to_complete_max)"
echo "  server peak RSS      $(peak_rss_mib) MiB"
stop_server

"$bin/dpbuild" teapot --grid "$large_grid" --levels 1 -o "$tmp/large/teapot.dps" -q
large_bytes=$(stat -c %s "$tmp/large/teapot.dps")
for mode in release keep; do
  extra=()
  [ "$mode" = keep ] && extra=(--keep-pages)
  start_server --root "$tmp/large" "${extra[@]}"
  "$bin/dpfetch" "127.0.0.1:$port" teapot --stats "$tmp/large_$mode.json" -q --timeout 300
  echo "large store (grid $large_grid, $((large_bytes / 1048576)) MiB), pages $mode:"
  printf "  streamed             %s bytes in %.2f s\n" "$(field "$tmp/large_$mode.json" bytes_received)" \
    "$(field "$tmp/large_$mode.json" seconds_to_complete)"
  echo "  server peak RSS      $(peak_rss_mib) MiB"
  stop_server
done
