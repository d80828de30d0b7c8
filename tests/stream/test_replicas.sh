#!/usr/bin/env bash
# dpserve scaled out: three replicas over the same stores behind nginx's TCP
# load balancer (the stream module), nginx started by this test on a free
# loopback port with a configuration in a temporary folder. The replicas take
# TLS and an access token, which pass through the balancer untouched (the
# certificate names 127.0.0.1, where nginx listens). Clients spread
# over the replicas (counted from the replicas' logs); the replica serving a
# client is SIGKILLed mid-stream and dpfetch --reconnect completes through
# another, its copy equal to the store byte for byte. nginx and the replicas
# are stopped on exit whatever happens.
set -u
bin=$1
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../../scripts/lib/nginx.sh"
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../lib/tls.sh"
replica_pids=() replica_ports=() fetch_pid=
cleanup() {
  local p
  [ -n "$fetch_pid" ] && kill -KILL "$fetch_pid" 2>/dev/null # also ends a stopped process
  stop_nginx
  for p in "${replica_pids[@]}"; do kill -KILL "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
replicas=3

# A small model for the spread, and one big enough (raw, ~36 MB) that it
# cannot all sit in the socket buffers of client, nginx and replica.
mkdir -p "$tmp/root" "$tmp/nginx"
check "openssl: test certificates" make_test_certs "$tmp"
echo "replica-token-$RANDOM$RANDOM" > "$tmp/token"
access=(--tls --ca "$tmp/ca.pem" --token-file "$tmp/token")
check "dpbuild sphere8" timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/root/sphere8.dps" --grid 10 -q
check "dpbuild big teapot" timeout 120 "$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 135 --codec raw \
  --no-simplify -q
# dpserve itself, not under timeout: the replicas are SIGKILLed by their pids (cleanup kills them all).
for r in $(seq 1 $replicas); do
  DP_SERVER_LIFETIME=0 start_server "$bin" "$tmp/replica$r.log" --root "$tmp/root" --idle-timeout 20 \
    --tls-cert "$tmp/server.pem" --tls-key "$tmp/server.key" --token-file "$tmp/token"
  check "replica $r starts" test -n "$port"
  replica_pids+=("$server_pid") replica_ports+=("$port")
done
server_pid=

# nginx on a free loopback port (start_nginx picks it and retries should another process take it).
config="stream {
  upstream dpserve {
$(for p in "${replica_ports[@]}"; do echo "    server 127.0.0.1:$p max_fails=1 fail_timeout=30s;"; done)
  }
  server {
    listen 127.0.0.1:@PORT@;
    proxy_pass dpserve;
    proxy_connect_timeout 2s;
    proxy_timeout 60s;
  }
}"
lb=
start_nginx "$tmp/nginx" "$config" && lb=$nginx_port
check "nginx starts on a free port (${lb:-none}; $(tail -n 1 "$tmp/nginx/error.log" 2>/dev/null))" test -n "$lb"
[ -n "$lb" ] || { echo "replicas: $pass passed, $failures failed"; exit 1; }

# Spread: 12 sessions at once, round robin over the replicas.
check "12 clients through nginx complete" timeout 120 "$bin/dpfetch" "127.0.0.1:$lb" sphere8 --clients 12 \
  --timeout 60 --stats "$tmp/spread.json" -q "${access[@]}"
check "all 12 complete" test "$(json_number "$tmp/spread.json" clients_complete)" = 12
counts=()
for r in $(seq 1 $replicas); do counts+=("$(grep -c 'model sphere8 .*ended: client bye: complete' "$tmp/replica$r.log")"); done
total=0
for c in "${counts[@]}"; do total=$((total + c)); done
check "sessions per replica ${counts[*]}: 12 in all" test "$total" -eq 12
for r in $(seq 1 $replicas); do
  check "replica $r served at least 2 of 12 (${counts[$((r - 1))]})" test "${counts[$((r - 1))]}" -ge 2
done

# One client of the big model, frozen (SIGSTOP) while chunk data waits in its socket (more than
# the Welcome and ModelInfo: at least 256 KiB) and its replica has not logged the session's end:
# the stream is surely mid-way. That replica is SIGKILLed.
"$bin/dpfetch" "127.0.0.1:$lb" teapot -o "$tmp/copy.dps" --reconnect --timeout 90 --stats "$tmp/fetch.json" -q \
  "${access[@]}" \
  2> "$tmp/fetch.err" & # not under timeout: frozen by its pid (--timeout bounds it; cleanup kills it)
fetch_pid=$!
serving= pending=0
for _ in $(seq 1 1000); do
  kill -STOP "$fetch_pid"
  pending=$(ss -tnH state established "( dport = :$lb )" | awk '{s += $1} END {print s + 0}')
  serving=
  for r in $(seq 1 $replicas); do
    [ -n "$(ss -tnH state established "( sport = :${replica_ports[$((r - 1))]} )")" ] && serving=$r
  done
  if [ "$pending" -ge 262144 ] && [ -n "$serving" ] && [ "$(grep -c 'model teapot' "$tmp/replica$serving.log")" = 0 ]; then
    break
  fi
  serving=
  kill -CONT "$fetch_pid"
  sleep 0.002
done
check "client frozen mid-stream on replica ${serving:-none} ($pending bytes waiting)" test -n "$serving"
if [ -n "$serving" ]; then
  kill -KILL "${replica_pids[$((serving - 1))]}"
  wait "${replica_pids[$((serving - 1))]}" 2>/dev/null
  replica_pids[$((serving - 1))]=
fi
kill -CONT "$fetch_pid"
wait "$fetch_pid"
fetch_status=$?
fetch_pid=
check "dpfetch --reconnect completes through another replica (status $fetch_status: $(tail -n 1 "$tmp/fetch.err"))" \
  test "$fetch_status" -eq 0
check "its copy equals the store byte for byte" cmp "$tmp/copy.dps" "$tmp/root/teapot.dps"
connections=$(json_number "$tmp/fetch.json" connections)
check "it reconnected (${connections:-no} connections)" test "${connections:-0}" -ge 2
finished_on=
for r in $(seq 1 $replicas); do
  [ "$r" = "$serving" ] && continue
  grep -q 'model teapot .*ended: client bye: complete' "$tmp/replica$r.log" && finished_on=$r
done
check "finished on another replica (${finished_on:-none}, killed ${serving:-none})" test -n "$finished_on"
chunk_count=$(timeout 60 "$bin/dpinfo" "$tmp/root/teapot.dps" --json | json_field /dev/stdin chunks)
resent=$(sed -n 's/.*model teapot chunks \([0-9]*\) .*ended: client bye: complete.*/\1/p' "$tmp/replica${finished_on:-1}.log")
check "the other replica sent only what was missing (${resent:-none} of $chunk_count chunks)" \
  test "${resent:-$chunk_count}" -lt "$chunk_count"
check "the killed replica logged no end for it" test "$(grep -c 'model teapot' "$tmp/replica${serving:-1}.log")" = 0

# Through the balancer as well, a client without the token is refused by name.
expect_fail "through nginx, no token: unauthorized" 1 "server error unauthorized" \
  "$bin/dpfetch" "127.0.0.1:$lb" sphere8 --tls --ca "$tmp/ca.pem" -q
check "nginx stops with exit 0" stop_nginx QUIT
echo "replicas: sessions per replica ${counts[*]}; replica ${serving:-none} killed with $pending bytes waiting;" \
  "finished on replica ${finished_on:-none} after ${connections:-no} connections," \
  "sending ${resent:-none} of $chunk_count chunks"
echo "replicas: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
