#!/usr/bin/env bash
# What TLS costs dpserve (a benchmark, not part of ctest: about a minute).
# One store (the unsimplified raw teapot, 9.7 MB), two servers over it: plain
# TCP, and TLS (a certificate from a CA made here with openssl) with an access
# token. RUNS times each, interleaved (machine noise drifts): dpfetch
# --clients N fetching the whole model; per run the aggregate throughput and
# the server's CPU (utime + stime from /proc over the run). Prints every run
# and the medians, and the TLS / plain ratios of the medians.
#   tests/bench/tls_cost.sh [BIN_DIR] [RUNS] [CLIENTS]   (defaults build/bin, 5, 16)
set -euo pipefail
bin=${1:-build/bin}
runs=${2:-5}
clients=${3:-16}
tmp=$(mktemp -d)
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null && wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../lib/tls.sh"
DP_SERVER_LIFETIME=0 # the servers' own /proc entries are read
ticks=$(getconf CLK_TCK)
cpu_ticks() { sed 's/^.*) //' "/proc/$1/stat" | awk '{print $12 + $13}'; }
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

make_test_certs "$tmp"
echo "bench-token-0123456789" > "$tmp/token"
mkdir -p "$tmp/root"
"$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --codec raw --no-simplify -q

start_server "$bin" "$tmp/plain.log" --root "$tmp/root" --max-sessions 512
plain_pid=$server_pid plain_port=$port
pids+=("$plain_pid")
start_server "$bin" "$tmp/tls.log" --root "$tmp/root" --max-sessions 512 \
  --tls-cert "$tmp/server.pem" --tls-key "$tmp/server.key" --token-file "$tmp/token"
tls_pid=$server_pid tls_port=$port
pids+=("$tls_pid")

echo "mode run MB_per_s server_cpu_s"
for r in $(seq 1 "$runs"); do
  for mode in plain tls; do
    if [ $mode = plain ]; then pid=$plain_pid p=$plain_port extra=(); else
      pid=$tls_pid p=$tls_port extra=(--tls --ca "$tmp/ca.pem" --token-file "$tmp/token"); fi
    c0=$(cpu_ticks "$pid")
    "$bin/dpfetch" "127.0.0.1:$p" teapot --clients "$clients" --timeout 300 --stats "$tmp/$mode.json" -q "${extra[@]}"
    c1=$(cpu_ticks "$pid")
    complete=$(sed -n 's/.*"clients_complete": *\([0-9]*\).*/\1/p' "$tmp/$mode.json")
    [ "$complete" = "$clients" ] || { echo "tls_cost: $complete of $clients $mode clients complete" >&2; exit 1; }
    mbps=$(sed -n 's/.*"aggregate_mb_per_s": *\([0-9.e+-]*\).*/\1/p' "$tmp/$mode.json")
    cpu=$(awk -v a="$c0" -v b="$c1" -v t="$ticks" 'BEGIN { printf "%.2f", (b - a) / t }')
    echo "$mode $r $(printf %.0f "$mbps") $cpu" | tee -a "$tmp/runs.txt"
  done
done
for mode in plain tls; do
  m=$(awk -v m=$mode '$1 == m {print $3}' "$tmp/runs.txt" | median)
  c=$(awk -v m=$mode '$1 == m {print $4}' "$tmp/runs.txt" | median)
  echo "median $mode: $m MB/s, server CPU $c s"
  eval "${mode}_mbps=$m ${mode}_cpu=$c"
done
awk -v a="$tls_mbps" -v b="$plain_mbps" -v c="$tls_cpu" -v d="$plain_cpu" \
  'BEGIN { printf "TLS / plain: throughput %.2f, server CPU %.2f\n", a / b, (d > 0 ? c / d : 0) }'
