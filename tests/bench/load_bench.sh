#!/usr/bin/env bash
# Load on loopback against one dpserve (a benchmark, not part of ctest: a few
# minutes). Every client has a --timeout; servers are stopped after each run
# and killed on exit, with any frozen client.
#  - 64 and 256 concurrent streaming clients (dpfetch --clients N), each
#    fetching the whole teapot (grid 70, raw codec, not simplified: 9.7 MB),
#    RUNS runs each with a fresh server: completion time percentiles over the
#    clients, aggregate throughput, the server's peak RSS (VmHWM) and CPU
#    (utime + stime from /proc over the run, and as a share of one core).
#  - A client that never reads (a dpfetch frozen by SIGSTOP once data waits in
#    its socket) while 8 other clients fetch a 36 MB store: the 8 clients'
#    median completion time with it against without it, RUNS of each,
#    interleaved; the ratio of the medians; server RSS with the frozen client.
#   tests/bench/load_bench.sh [BIN_DIR] [RUNS]   (defaults build/bin, 5)
set -euo pipefail
bin=${1:-build/bin}
runs=${2:-5}
tmp=$(mktemp -d)
cleanup() {
  # SIGKILL also ends a stopped process, which would otherwise wait forever.
  [ -n "$frozen_pid" ] && kill -KILL "$frozen_pid" 2>/dev/null
  [ -n "$server_pid" ] && kill -KILL "$server_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
# The server's own /proc entry is read: run dpserve itself (the trap still kills it).
DP_SERVER_LIFETIME=0
ticks=$(getconf CLK_TCK)
cpu_ticks() { sed 's/^.*) //' "/proc/$server_pid/stat" | awk '{print $12 + $13}'; }
kib() { awk -v k="$2" '$1 == k ":" {print $2}' "/proc/$1/status"; }
serve() { start_server "$bin" "$tmp/serve.log" "$@" || { echo "load_bench: dpserve did not start" >&2; exit 1; }; }

mkdir -p "$tmp/small" "$tmp/big"
"$bin/dpbuild" teapot -o "$tmp/small/teapot.dps" --codec raw --no-simplify -q
"$bin/dpbuild" teapot -o "$tmp/big/teapot.dps" --grid 135 --codec raw --no-simplify -q

# ---- N concurrent clients ------------------------------------------------------
echo "clients run complete p50_s p90_s p99_s max_s MB_per_s chunks_per_s server_hwm_kib server_cpu_s server_cpu_share" \
  > "$tmp/load.txt"
for n in 64 256; do
  for r in $(seq 1 "$runs"); do
    serve --root "$tmp/small" --max-sessions 512
    c0=$(cpu_ticks)
    t0=$(date +%s.%N)
    "$bin/dpfetch" "127.0.0.1:$port" teapot --clients "$n" --timeout 300 --stats "$tmp/load.json" -q ||
      echo "load_bench: dpfetch --clients $n exited $?" >&2
    t1=$(date +%s.%N)
    c1=$(cpu_ticks)
    hwm=$(kib "$server_pid" VmHWM)
    stop_server TERM || true
    python3 - "$tmp/load.json" "$n" "$r" "$hwm" "$c0" "$c1" "$ticks" "$t0" "$t1" >> "$tmp/load.txt" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n, r, hwm, c0, c1, ticks, t0, t1 = sys.argv[2:]
cpu = (int(c1) - int(c0)) / int(ticks)
print(n, r, j["clients_complete"], *(f"{j['seconds_to_complete_' + k]:.3f}" for k in ("median", "p90", "p99", "max")),
      f"{j['aggregate_mb_per_s']:.0f}", f"{j['chunks_per_s']:.0f}", hwm, f"{cpu:.2f}",
      f"{cpu / (float(t1) - float(t0)):.2f}")
PY
  done
done

# ---- one client that never reads -------------------------------------------------
serve --root "$tmp/big"
rss_idle=$(kib "$server_pid" VmRSS)
slow_client_runs "$bin" teapot "$runs" "$tmp" > "$tmp/slow.txt" ||
  { echo "load_bench: the slow-client runs failed" >&2; exit 1; }
stop_server TERM || true

python3 - "$tmp/load.txt" "$tmp/slow.txt" "$(stat -c %s "$tmp/small/teapot.dps")" "$(stat -c %s "$tmp/big/teapot.dps")" \
  "$rss_idle" <<'PY'
import statistics, sys
load = [l.split() for l in open(sys.argv[1])][1:]
slow = [l.split() for l in open(sys.argv[2])]
small, big, rss_idle = sys.argv[3:]
print(f"N concurrent clients, each the whole teapot store ({int(small):,} bytes, raw), one server; per run:")
print("| clients | run | complete | p50 s | p90 s | p99 s | max s | MB/s | chunks/s | server VmHWM MiB | server CPU s | CPU / wall |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for row in load:
    print("| " + " | ".join(row[:9] + [f"{int(row[9]) / 1024:.1f}"] + row[10:]) + " |")
for n in ("64", "256"):
    rows = [r for r in load if r[0] == n]
    med = lambda i: statistics.median(float(r[i]) for r in rows)
    print(f"{n} clients, median of {len(rows)} runs: p50 {med(3):.3f} s, p90 {med(4):.3f} s, p99 {med(5):.3f} s, "
          f"max {med(6):.3f} s, {med(7):.0f} MB/s, {med(8):.0f} chunks/s, server peak RSS {med(9) / 1024:.1f} MiB, "
          f"CPU {med(10):.2f} s ({med(11):.2f} of a core)")
base = [float(r[2]) for r in slow if r[1] == "0"]
froz = [float(r[2]) for r in slow if r[1] == "1"]
print(f"slow client: 8 clients fetching a {int(big):,}-byte store, median completion per run")
print(f"  without a frozen client: {' '.join(f'{x:.3f}' for x in base)} s, median {statistics.median(base):.3f} s")
print(f"  with one frozen client:  {' '.join(f'{x:.3f}' for x in froz)} s, median {statistics.median(froz):.3f} s")
print(f"  ratio of medians {statistics.median(froz) / statistics.median(base):.2f} (the issue asked for at most 1.5)")
print(f"  server RSS {rss_idle} KiB idle, at most {max(int(r[3]) for r in slow if r[1] == '1')} KiB with the frozen client")
PY
