#!/usr/bin/env bash
# Load on loopback, the same store served two ways (a benchmark, not part of
# ctest): 256 clients (one dpfetch --clients 256 process) fetching the
# whole-model view (three-quarter, then the rest: the whole store) through
# nginx over HTTP range requests (dpfetch --url) and through one dpserve,
# RUNS runs each, for the default single-level teapot store and the
# hierarchy (dpbuild teapot --levels 0). Per run: completion p50/p99 over the
# clients, aggregate throughput, the server's CPU (utime + stime from /proc
# over the run; nginx: master and its one worker) and peak resident memory
# (VmHWM; nginx: the worker), requests and bytes per client, and bytes per
# client over the single-level store's size. Client and server share this
# machine's cores. Prints a markdown report.
#   tests/bench/http_load_bench.sh [BIN_DIR] [RUNS] [CLIENTS]   (defaults build/bin, 3, 256)
set -euo pipefail
bin=${1:-build/bin}
runs=${2:-3}
clients=${3:-256}
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../../scripts/lib/nginx.sh"
cleanup() {
  [ -n "$server_pid" ] && kill -KILL "$server_pid" 2> /dev/null
  stop_nginx TERM || true
  rm -rf "$tmp"
}
trap cleanup EXIT
DP_SERVER_LIFETIME=0 # dpserve's own /proc entry is read
ulimit -n 8192 2> /dev/null || true
ticks=$(getconf CLK_TCK)
cpu_ticks() { local p s=0; for p in "$@"; do s=$((s + $(sed 's/^.*) //' "/proc/$p/stat" | awk '{print $12 + $13}'))); done; echo $s; }
hwm() { awk '$1 == "VmHWM:" {print $2}' "/proc/$1/status"; }

mkdir -p "$tmp/www" "$tmp/nginx"
"$bin/dpbuild" teapot -o "$tmp/www/single.dps" --levels 1 -q
"$bin/dpbuild" teapot -o "$tmp/www/levels.dps" --levels 0 -q
single_bytes=$(stat -c %s "$tmp/www/single.dps")
cat > "$tmp/nginx.conf.in" << EOF
worker_rlimit_nofile 8192;
http {
  @HTTP_TEMPS@
  access_log off;
  keepalive_requests 100000;
  default_type application/octet-stream;
  server { listen 127.0.0.1:@PORT@ backlog=4096; root $tmp/www; }
}
EOF

echo "store server run complete p50_s p99_s MB_per_s cpu_s hwm_kib requests_per_client bytes_per_client" > "$tmp/rows.txt"
row() { # STORE SERVER RUN JSON CPU_TICKS HWM
  python3 - "$@" "$ticks" >> "$tmp/rows.txt" << 'PY'
import json, sys
store, server, run, path, cpu, hwm, ticks = sys.argv[1:]
j = json.load(open(path))
print(store, server, run, j["clients_complete"], f"{j['seconds_to_complete_median']:.3f}", f"{j['seconds_to_complete_p99']:.3f}",
      f"{j['aggregate_mb_per_s']:.1f}", f"{int(cpu) / int(ticks):.2f}", hwm, f"{j['requests_per_client']:.1f}",
      f"{j['bytes_per_client']:.0f}")
PY
}
for store in single levels; do
  mkdir -p "$tmp/root-$store"
  cp "$tmp/www/$store.dps" "$tmp/root-$store/teapot.dps"
  for r in $(seq 1 "$runs"); do
    # nginx: master and worker.
    start_nginx "$tmp/nginx" "@$tmp/nginx.conf.in" || { echo "http_load_bench: nginx did not start" >&2; exit 1; }
    master=$(cat "$tmp/nginx/nginx.pid")
    worker=$(ps -o pid= --ppid "$master" | head -n 1 | tr -d ' ')
    c0=$(cpu_ticks "$master" "$worker")
    "$bin/dpfetch" --url "http://127.0.0.1:$nginx_port/$store.dps" --clients "$clients" --timeout 300 \
      --stats "$tmp/http.json" -q || echo "http_load_bench: dpfetch --url exited $?" >&2
    c1=$(cpu_ticks "$master" "$worker")
    row "$store" nginx "$r" "$tmp/http.json" $((c1 - c0)) "$(hwm "$worker")"
    stop_nginx TERM || true
    # dpserve.
    start_server "$bin" "$tmp/serve.log" --root "$tmp/root-$store" --max-sessions 512 ||
      { echo "http_load_bench: dpserve did not start" >&2; exit 1; }
    c0=$(cpu_ticks "$server_pid")
    "$bin/dpfetch" "127.0.0.1:$port" teapot --clients "$clients" --timeout 300 --stats "$tmp/tcp.json" -q ||
      echo "http_load_bench: dpfetch exited $?" >&2
    c1=$(cpu_ticks "$server_pid")
    row "$store" dpserve "$r" "$tmp/tcp.json" $((c1 - c0)) "$(hwm "$server_pid")"
    stop_server TERM || true
  done
done

python3 - "$tmp/rows.txt" "$single_bytes" "$(stat -c %s "$tmp/www/levels.dps")" "$clients" << 'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])][1:]
single, levels, clients = int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
print(f"{clients} clients, each fetching the whole-model view (all of the store), one server on loopback;")
print(f"stores: single-level `dpbuild teapot --levels 1` ({single:,} bytes), hierarchy `dpbuild teapot --levels 0` ({levels:,} bytes).")
print("Per run:\n")
print("| store | server | run | complete | p50 s | p99 s | MB/s | server CPU s | server peak RSS KiB | requests/client | bytes/client | bytes/client over single-level store |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    if r[1] == "dpserve": r[9] = "1 session"
    print("| " + " | ".join(r) + f" | {int(r[10]) / single:.3f} |")
print("\nMedians over the runs:\n")
print("| store | server | p50 s | p99 s | MB/s | server CPU s | server peak RSS KiB | requests/client | bytes/client over single-level store |")
print("|---|---|---|---|---|---|---|---|---|")
for store in ("single", "levels"):
    for server in ("nginx", "dpserve"):
        sel = [r for r in rows if r[0] == store and r[1] == server]
        med = lambda i: statistics.median(float(r[i]) for r in sel)
        requests = f"{med(9):.1f}" if server == "nginx" else "1 session"
        print(f"| {store} | {server} | {med(4):.3f} | {med(5):.3f} | {med(6):.1f} | {med(7):.2f} | {med(8):.0f} | "
              f"{requests} | {med(10) / single:.3f} |")
PY
