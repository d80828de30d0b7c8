#!/usr/bin/env bash
# dpserve and dpfetch through their real binaries, on loopback: a streamed copy
# equals the served store byte for byte, a close-up receives less than the
# store before its view is complete, the built-in teapot is built into the
# cache once, and SIGTERM / SIGINT stop the server with exit status 0.
set -u
bin=$1
tmp=$(mktemp -d)
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"

mkdir -p "$tmp/root"
# The teapot as one level of one chunk per patch (the close-up below counts
# per-patch chunks); sphere8 with levels of detail (2 at grid 10), whose copy
# must come back byte for byte too.
timeout 120 "$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 30 --levels 1 -q
timeout 120 "$bin/dpbuild" sphere8 -o "$tmp/root/sphere8.dps" --grid 10 --levels 0 -q
check "sphere8 has levels of detail" bash -c "timeout 60 '$bin/dpinfo' '$tmp/root/sphere8.dps' --json | grep -q '\"level_count\":2'"
printf 'not a store' > "$tmp/root/broken.dps"

check "dpserve starts" start_server "$bin" "$tmp/serve.log" --root "$tmp/root" --idle-timeout 5
check "broken store skipped and named" grep -q "skipping.*broken.dps" "$tmp/serve.log"

# Streamed copies equal the served stores.
check "dpfetch teapot" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot -o "$tmp/copy.dps" --stats "$tmp/all.json" -q
check "teapot copy byte for byte" cmp -s "$tmp/copy.dps" "$tmp/root/teapot.dps"
check "dpfetch sphere8" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" sphere8 -o "$tmp/sphere.dps" -q
check "sphere8 copy byte for byte" cmp -s "$tmp/sphere.dps" "$tmp/root/sphere8.dps"
check "stats: first chunk time" awk -v t="$(json_number "$tmp/all.json" seconds_to_first_chunk)" 'BEGIN { exit !(t != "" && t > 0) }'

# A close-up of the front: less than the whole store before its view is done; then the back brings the rest.
check "dpfetch close-up then back" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot --view front@0.2 --view back \
  --stats "$tmp/views.json" -q
store_bytes=$(stat -c %s "$tmp/root/teapot.dps")
first_bytes=$(sed -n '/"views"/,$p' "$tmp/views.json" | json_number /dev/stdin bytes_received)
first_chunks=$(sed -n '/"views"/,$p' "$tmp/views.json" | json_number /dev/stdin chunks_held)
check "close-up received fewer bytes than the store ($first_bytes < $store_bytes)" test "$first_bytes" -lt "$store_bytes"
check "close-up held fewer chunks than 32 ($first_chunks)" test "$first_chunks" -lt 32
check "then complete" test "$(json_number "$tmp/views.json" chunks_held)" = 32

# Failures are named, not hangs.
timeout 30 "$bin/dpfetch" "127.0.0.1:$port" kettle -q 2> "$tmp/err.txt"
check "unknown model exit 1" test $? -eq 1
check "unknown model named" grep -q "unknown_model" "$tmp/err.txt"

check "SIGTERM exits 0" stop_server TERM
check "one log line per session" test "$(grep -c 'ended:' "$tmp/serve.log")" -eq 4
check "shutdown logged" grep -q "received SIGTERM" "$tmp/serve.log"

# No --root: the built-in teapot, built into the cache folder once.
check "dpserve builtin starts" start_server "$bin" "$tmp/builtin.log" --cache "$tmp/cache"
check "built into the cache" test -f "$tmp/cache/teapot.dps"
check "dpfetch builtin" timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot -o "$tmp/builtin.dps" -q
check "builtin copy byte for byte" cmp -s "$tmp/builtin.dps" "$tmp/cache/teapot.dps"
# The server's default is what `dpbuild teapot` writes by default (simplified, dpq), byte for byte.
timeout 120 "$bin/dpbuild" teapot -o "$tmp/default.dps" -q
check "builtin store is dpbuild's default" cmp -s "$tmp/cache/teapot.dps" "$tmp/default.dps"
check "builtin store is dpq" test "$(timeout 60 "$bin/dpinfo" "$tmp/cache/teapot.dps" --json | json_field /dev/stdin codec)" = '"dpq"'
check "SIGINT exits 0" stop_server INT
check "dpserve builtin restarts" start_server "$bin" "$tmp/again.log" --cache "$tmp/cache"
check "first start built the cache" grep -q building "$tmp/builtin.log"
check "cache reused: nothing built ($(grep -c building "$tmp/again.log") lines)" test "$(grep -c building "$tmp/again.log")" = 0
check "SIGTERM exits 0 again" stop_server TERM
# A cache from before the hierarchy was the default holds one level (a dpq teapot): rebuilt.
mkdir -p "$tmp/old-cache" && cp "$tmp/root/teapot.dps" "$tmp/old-cache/teapot.dps"
check "dpserve builtin over a single-level cache starts" start_server "$bin" "$tmp/old.log" --cache "$tmp/old-cache"
check "single-level cache rebuilt" grep -q building "$tmp/old.log"
check "rebuilt cache is dpbuild's default" cmp -s "$tmp/old-cache/teapot.dps" "$tmp/default.dps"
check "SIGTERM exits 0 after the rebuild" stop_server TERM

# Bad command lines.
expect_fail "missing root: exit 1, named" 1 "io: .*nowhere: cannot list" "$bin/dpserve" --root "$tmp/nowhere" --port 0
expect_fail "no server: exit 1, named" 1 "cannot connect: Connection refused" "$bin/dpfetch" "127.0.0.1:1" teapot -q
expect_fail "bad endpoint: exit 1, named" 1 "'nowhere' is not HOST:PORT" "$bin/dpfetch" nowhere teapot -q

echo "dpserve: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
