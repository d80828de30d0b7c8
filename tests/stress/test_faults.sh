#!/usr/bin/env bash
# Faults through the real binaries, loopback only, every loop bounded:
#  - dpbuild SIGKILLed at random points while overwriting a store, and
#    writing into a full disk (ulimit -f, SIGXFSZ ignored so write() fails with
#    EFBIG): the previous store stays intact under the final name;
#  - a store damaged on disk before dpserve opens it: that chunk is refused
#    with a logged error, the others still stream, the server stays up;
#  - dpserve SIGKILLed mid-stream and restarted on the same port: a
#    --reconnect dpfetch completes and its copy equals the store;
#  - four clients that never read: another client still completes and the
#    server's RSS stays bounded; one that never reads: 8 others complete within
#    1.5x of their time without it (ratio of medians of 5 interleaved runs);
#  - 1,000 connect/close cycles and 100 sessions opened and abandoned: the
#    server's fd count returns to its baseline and its RSS stays bounded.
set -u
bin=$1
tmp=$(mktemp -d)
server_pid=
fetch_pid=
stalled=()
cleanup() {
  # SIGKILL also ends stopped processes, which would otherwise wait forever.
  for p in "${stalled[@]}"; do kill -KILL "$p" 2>/dev/null; done
  [ -n "$fetch_pid" ] && kill -KILL "$fetch_pid" 2>/dev/null
  [ -n "$frozen_pid" ] && kill -KILL "$frozen_pid" 2>/dev/null
  [ -n "$server_pid" ] && kill -KILL "$server_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
# These tests SIGKILL the server and read its /proc entry: run dpserve itself, not under timeout
# (the cleanup trap still kills it).
DP_SERVER_LIFETIME=0
kill_server() { stop_server KILL || true; }
fds_of() { ls "/proc/$1/fd" | wc -l; }
rss_kib_of() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status"; }

# ---- dpbuild killed while overwriting --------------------------------------
mkdir -p "$tmp/out"
"$bin/dpbuild" sphere8 -o "$tmp/out/m.dps" --grid 10 -q
cp "$tmp/out/m.dps" "$tmp/old.dps"
# The new build: a different, slower model, so a kill can land in sampling,
# simplification, encoding or the write.
"$bin/dpbuild" teapot -o "$tmp/new.dps" --grid 60 -q
survived=0
finished=0
for i in $(seq 1 8); do
  "$bin/dpbuild" teapot -o "$tmp/out/m.dps" --grid 60 -q &
  pid=$!
  # 0.1 to 1.5 s: the build takes about 1.2 s here, so kills land in every phase and some builds finish.
  t=$(( (RANDOM % 15) + 1 ))
  sleep "$((t / 10)).$((t % 10))"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  cmp -s "$tmp/out/m.dps" "$tmp/new.dps" && finished=$((finished + 1))
  # Whatever moment the kill hit, the final name holds a whole store: the old one or the finished new one.
  if cmp -s "$tmp/out/m.dps" "$tmp/old.dps" || cmp -s "$tmp/out/m.dps" "$tmp/new.dps"; then
    survived=$((survived + 1))
  fi
  cp "$tmp/old.dps" "$tmp/out/m.dps"
done
echo "killed dpbuild: $finished of 8 builds finished before the kill"
check "killed dpbuild: final name always a whole store ($survived of 8)" test "$survived" -eq 8
check "killed dpbuild: store verifies" bash -c "'$bin/dpinfo' '$tmp/out/m.dps' --verify > /dev/null"
# SIGKILL leaves the temporary behind (nothing can remove it), never under the final name.
rm -f "$tmp"/out/.m.dps.tmp.*

# ---- full disk ---------------------------------------------------------------
# 64 KiB file size limit: the raw teapot store (about 450 KB) does not fit.
bash -c "trap '' XFSZ; ulimit -f 64; exec '$bin/dpbuild' teapot -o '$tmp/out/m.dps' --grid 40 --codec raw -q" 2> "$tmp/full.err"
check "full disk: exit 1" test $? -eq 1
check "full disk: error names the file" grep -q "m.dps: write failed" "$tmp/full.err"
check "full disk: previous store intact" cmp -s "$tmp/out/m.dps" "$tmp/old.dps"
check "full disk: no temporary left" test -z "$(ls -A "$tmp/out" | grep -v '^m.dps$')"

# ---- a damaged store ----------------------------------------------------------
mkdir -p "$tmp/root"
"$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 30 --codec raw -q
"$bin/dpbuild" sphere8 -o "$tmp/root/sphere8.dps" --grid 10 -q
cp "$tmp/root/teapot.dps" "$tmp/teapot.good"
# Flip one byte in the middle of the file: inside some chunk's payload (payloads are nearly all of it).
size=$(stat -c %s "$tmp/root/teapot.dps")
printf '\xff' | dd of="$tmp/root/teapot.dps" bs=1 seek=$((size / 2)) conv=notrunc status=none
check "damaged: dpinfo names the chunk" bash -c "'$bin/dpinfo' '$tmp/root/teapot.dps' 2>&1 | grep -q 'payload checksum mismatch'"
check "damaged: dpserve starts" start_server "$bin" "$tmp/damaged.log" --root "$tmp/root"
timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot --timeout 5 --stats "$tmp/damaged.json" -q 2> "$tmp/damaged.err"
check "damaged: dpfetch does not complete (exit 2)" test $? -eq 2
check "damaged: the other 31 chunks arrived" test "$(json_number "$tmp/damaged.json" chunks_held)" = 31
check "damaged: refusal logged" grep -q "model teapot: .*chunk [0-9]* .*payload checksum mismatch, not sent" "$tmp/damaged.log"
check "damaged: server still up" kill -0 "$server_pid"
check "damaged: other model still streams" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" sphere8 -o "$tmp/s.dps" -q
check "damaged: copy byte for byte" cmp -s "$tmp/s.dps" "$tmp/root/sphere8.dps"
kill_server
cp "$tmp/teapot.good" "$tmp/root/teapot.dps"

# ---- dpserve killed mid-stream, restarted, --reconnect completes -------------
# A store big enough (raw, ~36 MB) that it cannot all sit in loopback socket buffers.
mkdir -p "$tmp/big"
"$bin/dpbuild" teapot -o "$tmp/big/teapot.dps" --grid 135 --codec raw --no-simplify -q
big_bytes=$(stat -c %s "$tmp/big/teapot.dps")
check "restart: dpserve starts" start_server "$bin" "$tmp/r1.log" --root "$tmp/big"
fixed_port=$port
"$bin/dpfetch" "127.0.0.1:$fixed_port" teapot -o "$tmp/big.copy" --reconnect --timeout 60 -q 2> "$tmp/fetch.err" &
fetch_pid=$!
# Freeze the client while data is waiting in its socket (so the stream has
# begun) and the server has not logged the session's end (so it has not
# finished): then the kill surely lands mid-stream.
mid_stream=no
for _ in $(seq 1 500); do
  kill -STOP "$fetch_pid"
  pending=$(ss -tnH state established "( dport = :$fixed_port )" | awk '{s += $1} END {print s + 0}')
  if [ "$pending" -gt 0 ] && ! grep -q "ended:" "$tmp/r1.log"; then mid_stream=yes; break; fi
  kill -CONT "$fetch_pid"
  sleep 0.002
done
check "restart: client frozen mid-stream ($pending bytes waiting, store $big_bytes)" test "$mid_stream" = yes
kill_server
kill -CONT "$fetch_pid"
sleep 0.3
DP_SERVER_PORT=$fixed_port
check "restart: dpserve restarts on the same port" start_server "$bin" "$tmp/r2.log" --root "$tmp/big"
unset DP_SERVER_PORT
wait "$fetch_pid"
fetch_status=$?
fetch_pid=
check "restart: --reconnect dpfetch completes (status $fetch_status)" test "$fetch_status" -eq 0
check "restart: copy equals the store" cmp -s "$tmp/big.copy" "$tmp/big/teapot.dps"

# ---- clients that never read: the server's memory stays bounded --------------
# Four dpfetch frozen (SIGSTOP) once data waits in their sockets: their
# sessions stall on full socket buffers with at most --max-in-flight queued each.
rss_idle=$(rss_kib_of "$server_pid")
stalled=()
frozen=0
for _ in 1 2 3 4; do
  "$bin/dpfetch" "127.0.0.1:$fixed_port" teapot --timeout 60 -q &
  p=$!
  stalled+=("$p")
  freeze_when_pending "$p" "$fixed_port" && frozen=$((frozen + 1))
done
check "stalled: 4 clients frozen with data waiting ($frozen)" test "$frozen" -eq 4
check "stalled: a reading client still completes" timeout 60 "$bin/dpfetch" "127.0.0.1:$fixed_port" teapot -o "$tmp/big.copy2" -q
check "stalled: its copy equals the store" cmp -s "$tmp/big.copy2" "$tmp/big/teapot.dps"
rss_stalled=$(rss_kib_of "$server_pid")
echo "stalled: server RSS $rss_idle -> $rss_stalled KiB with 4 clients that never read (store $big_bytes bytes)"
check "stalled: RSS grew by under 16 MiB" test $((rss_stalled - rss_idle)) -lt 16384
for p in "${stalled[@]}"; do kill -KILL "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
stalled=()

# ---- a client that never reads does not slow the others ----------------------
# The issue's bound: other sessions complete within 1.5x of a run without it. Single runs spread
# twofold on a shared 2-core machine, so: the ratio of the medians of 5 runs each, interleaved.
slow_status=0
slow_client_runs "$bin" teapot 5 "$tmp" > "$tmp/slow.txt" || slow_status=$?
check "slow client: every run completes, a client frozen mid-stream in each" test "$slow_status" -eq 0
slow_ratio=$(python3 -c 'import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
median = lambda frozen: statistics.median(float(r[2]) for r in rows if r[1] == frozen)
print("%.3f" % (median("1") / median("0")))' "$tmp/slow.txt")
echo "slow client: 8 clients' median completion with / without a frozen client, medians of 5: $slow_ratio"
check "slow client: ratio of medians '$slow_ratio' within 1.5" awk -v r="$slow_ratio" 'BEGIN { exit !(r != "" && r <= 1.5) }'
kill_server

# ---- connect/close cycles and abandoned sessions: no fd or memory leak -------
check "leak: dpserve starts" start_server "$bin" "$tmp/leak.log" --root "$tmp/root" --idle-timeout 30
timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot -q # warm up: first session's allocations
sleep 0.2
fds_before=$(fds_of "$server_pid")
rss_before=$(rss_kib_of "$server_pid")
for _ in $(seq 1 1000); do
  exec {sock}<>"/dev/tcp/127.0.0.1/$port" && exec {sock}<&-
done
# 100 sessions opened and abandoned mid-stream: dpfetch killed while it streams.
for _ in $(seq 1 100); do
  "$bin/dpfetch" "127.0.0.1:$port" teapot -q --timeout 10 &
  p=$!
  sleep 0.01
  kill -KILL "$p" 2>/dev/null
  wait "$p" 2>/dev/null
done
# Sessions end asynchronously: wait (bounded) for the server to close them.
fds_after=
for _ in $(seq 1 100); do
  fds_after=$(fds_of "$server_pid")
  [ "$fds_after" -le "$fds_before" ] && break
  sleep 0.1
done
rss_after=$(rss_kib_of "$server_pid")
echo "leak: fds $fds_before -> $fds_after, RSS $rss_before -> $rss_after KiB"
check "leak: fds back to $fds_before (now $fds_after)" test "$fds_after" -le "$fds_before"
check "leak: RSS grew by under 4 MiB ($rss_before -> $rss_after KiB)" test $((rss_after - rss_before)) -lt 4096
check "leak: server still serves" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" sphere8 -q
kill_server

echo "faults: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
