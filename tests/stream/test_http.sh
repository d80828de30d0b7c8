#!/usr/bin/env bash
# dpview --url and dpfetch --url against a real nginx (Debian's, started here
# on a free loopback port, stopped on exit whatever happens): the picture from
# --url equals, byte for byte, the pictures from --store and --connect (a
# dpserve on the same files), for a one-level store and a hierarchy; the copy
# dpfetch -o writes equals the store; a byte flipped in a node's payload: that
# node refused and named, the rest drawn, exit status 3; a window (under an
# Xvfb started here) draws the same picture as headless; nginx with ranges
# off (max_ranges 0): refused, named, not downloaded whole; nginx stopped
# mid-stream and started again: --reconnect completes with the same picture;
# the file replaced meanwhile: the change is named; a location that wants a
# bearer token: 401 and 403 named, the right token streams.
set -u
bin=$1
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../../scripts/lib/nginx.sh"
bg_pid=
cleanup() {
  [ -n "$bg_pid" ] && kill "$bg_pid" 2> /dev/null
  stop_xvfb
  stop_server TERM
  stop_nginx TERM
  rm -rf "$tmp"
}
trap cleanup EXIT
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../lib/xvfb.sh"
size=320x240
www=$tmp/www
mkdir -p "$www"/{slow,noranges,private,damaged,changing} "$tmp/nginx"

# The single level, 68 KB in 32 nodes: coalescing and the close-up below need many nodes (sphere8 is a hierarchy).
timeout 120 "$bin/dpbuild" teapot -o "$www/teapot.dps" --levels 1 -q
timeout 120 "$bin/dpbuild" sphere8 -o "$www/sphere8.dps" --grid 10 --levels 0 -q
for d in slow noranges private damaged changing; do cp "$www/teapot.dps" "$www/$d/teapot.dps"; done
chunks=$(timeout 60 "$bin/dpinfo" "$www/teapot.dps" --json | json_field /dev/stdin chunks)
store_bytes=$(stat -c %s "$www/teapot.dps")
# One byte flipped in the middle of the file: inside a node's payload (payloads are nearly all of it).
printf '\xff' | dd of="$www/damaged/teapot.dps" bs=1 seek=$((store_bytes / 2)) conv=notrunc status=none

cat > "$tmp/nginx.conf.in" << EOF
http {
  @HTTP_TEMPS@
  default_type application/octet-stream;
  server {
    listen 127.0.0.1:@PORT@;
    root $www;
    location /slow/ { limit_rate 8k; }
    location /changing/ { limit_rate 8k; }
    location /noranges/ { max_ranges 0; }
    location /private/ {
      if (\$http_authorization = "") { return 401; }
      if (\$http_authorization != "Bearer s3cret") { return 403; }
    }
  }
}
EOF
check "nginx starts" start_nginx "$tmp/nginx" "@$tmp/nginx.conf.in"
url=http://127.0.0.1:$nginx_port
check "dpserve starts" start_server "$bin" "$tmp/serve.log" --root "$www" --idle-timeout 30

# ---- the same picture from --url, --store and --connect ---------------------
for model in teapot sphere8; do
  check "$model: dpview --store" timeout 60 "$bin/dpview" --store "$www/$model.dps" --headless --size $size \
    --out "$tmp/$model.store.png"
  check "$model: dpview --connect" timeout 60 "$bin/dpview" --connect "127.0.0.1:$port" --model $model --headless \
    --size $size --out "$tmp/$model.connect.png" --timeout 30
  check "$model: dpview --url" timeout 60 "$bin/dpview" --url "$url/$model.dps" --headless --size $size \
    --out "$tmp/$model.url.png" --stats "$tmp/$model.url.json" --progress-dir "$tmp/$model.progress" --timeout 30
  check "$model: --url picture equals --store's" cmp -s "$tmp/$model.url.png" "$tmp/$model.store.png"
  check "$model: --url picture equals --connect's" cmp -s "$tmp/$model.url.png" "$tmp/$model.connect.png"
  timeout 60 "$bin/dpcompare" "$tmp/$model.url.png" "$tmp/$model.store.png" --json > "$tmp/$model.cmp.json"
  check "$model: dpcompare max_abs_interior 0" test "$(json_field "$tmp/$model.cmp.json" max_abs_interior)" = 0
  check "$model: stats complete" test "$(json_field "$tmp/$model.url.json" state)" = '"complete"'
  check "$model: progress frames written" test -s "$tmp/$model.progress/frame_0000.png"
  check "$model: dpfetch --url -o" timeout 60 "$bin/dpfetch" --url "$url/$model.dps" -o "$tmp/$model.copy.dps" \
    --stats "$tmp/$model.fetch.json" -q
  check "$model: copy equals the store byte for byte" cmp -s "$tmp/$model.copy.dps" "$www/$model.dps"
done
requests=$(json_number "$tmp/teapot.fetch.json" requests)
check "teapot: neighbouring nodes coalesced ($requests requests for $chunks nodes)" test "$requests" -lt "$chunks"
check "teapot: several requests ($requests)" test "$requests" -ge 3
check "teapot: every node held" test "$(json_number "$tmp/teapot.fetch.json" chunks_held)" = "$chunks"

# A close-up fetched --visible-only: less than the store.
check "close-up --visible-only" timeout 60 "$bin/dpfetch" --url "$url/teapot.dps" --view front@0.2 --visible-only \
  --stats "$tmp/close.json" -q
held=$(json_number "$tmp/close.json" chunks_held)
check "close-up: fewer nodes than the store ($held < $chunks)" test "$held" -lt "$chunks"

# ---- in a window (an Xvfb started here): the same picture ---------------------
check "Xvfb started" start_xvfb "$tmp" 200
check "window --url exit 0" env DISPLAY="$xvfb_display" timeout 60 "$bin/dpview" --url "$url/teapot.dps" \
  --size $size --until-complete --out "$tmp/window.png" --timeout 30
check "window --url picture equals --store's" cmp -s "$tmp/window.png" "$tmp/teapot.store.png"
stop_xvfb

# ---- a damaged node ---------------------------------------------------------
timeout 60 "$bin/dpview" --url "$url/damaged/teapot.dps" --headless --size $size --out "$tmp/damaged.png" \
  --stats "$tmp/damaged.json" --timeout 30 2> "$tmp/damaged.err"
check "damaged: dpview exit 3" test $? -eq 3
check "damaged: the node named" grep -Eq "damaged: node [0-9]+ .*payload checksum mismatch" "$tmp/damaged.err"
check "damaged: the rest drawn ($((chunks - 1)) chunks)" test "$(json_field "$tmp/damaged.json" chunks)" = $((chunks - 1))
check "damaged: picture written" test -s "$tmp/damaged.png"
expect_fail "damaged: dpfetch exit 3, no copy" 3 "1 damaged node.*no copy written" \
  "$bin/dpfetch" --url "$url/damaged/teapot.dps" -o "$tmp/damaged.copy.dps" -q
check "damaged: no copy" test ! -e "$tmp/damaged.copy.dps"

# ---- ranges off, missing files, credentials ----------------------------------
expect_fail "max_ranges 0: refused and named" 1 "ignores Range requests \(200 OK" \
  "$bin/dpfetch" --url "$url/noranges/teapot.dps" --stats "$tmp/noranges.json" -q
got=$(json_number "$tmp/noranges.json" bytes_received)
check "max_ranges 0: not downloaded whole ($got of $store_bytes bytes)" test "$got" -lt $((store_bytes / 2))
expect_fail "dpview, max_ranges 0: refused" 1 "ignores Range requests" \
  "$bin/dpview" --url "$url/noranges/teapot.dps" --headless --out "$tmp/x.png" --timeout 30
expect_fail "missing file: 404 named" 1 "404 Not Found" "$bin/dpfetch" --url "$url/kettle.dps" -q
expect_fail "no token: 401 named" 1 "401 Unauthorized" "$bin/dpfetch" --url "$url/private/teapot.dps" -q
expect_fail "wrong token: 403 named" 1 "403 Forbidden" \
  "$bin/dpfetch" --url "$url/private/teapot.dps" --header "Authorization: Bearer guess" -q
check "right token streams" timeout 60 "$bin/dpfetch" --url "$url/private/teapot.dps" \
  --header "Authorization: Bearer s3cret" -o "$tmp/private.copy.dps" -q
check "right token: copy equals the store" cmp -s "$tmp/private.copy.dps" "$www/teapot.dps"
printf 'not a store, but long enough to hold a header of 256 bytes%0200d' 0 > "$www/notastore.dps"
expect_fail "not a store: named" 1 "bad_magic" "$bin/dpfetch" --url "$url/notastore.dps" -q

# ---- nginx stopped mid-stream and started again --------------------------------
# Node ranges run at 8 KB/s each (limit_rate): once the client holds two connections to
# nginx (the index's, kept alive, and a node request's), node requests are running, for
# a second or more; nginx is stopped then.
node_requests_running() { # up to 30 s
  local i
  for i in $(seq 1 300); do
    [ "$(ss -tnH state established "( dport = :$nginx_port )" | wc -l)" -ge 2 ] && return 0
    sleep 0.1
  done
  return 1
}
timeout 120 "$bin/dpview" --url "$url/slow/teapot.dps" --reconnect --headless --size $size --out "$tmp/restart.png" \
  --stats "$tmp/restart.json" --timeout 90 2> "$tmp/restart.err" &
bg_pid=$!
check "restart: node requests running" node_requests_running
fixed_port=$nginx_port
check "restart: nginx stopped mid-stream" stop_nginx TERM
sleep 1
NGINX_PORT=$fixed_port
check "restart: nginx starts again on the same port" start_nginx "$tmp/nginx" "@$tmp/nginx.conf.in"
unset NGINX_PORT
wait "$bg_pid"
status=$?
bg_pid=
check "restart: --reconnect completes (exit $status)" test "$status" -eq 0
check "restart: a transfer was cut mid-stream" grep -q "connection to .* lost (.*partial file" "$tmp/restart.err"
check "restart: same picture" cmp -s "$tmp/restart.png" "$tmp/teapot.store.png"
check "restart: complete" test "$(json_field "$tmp/restart.json" state)" = '"complete"'

# ---- the file replaced while the client reads it --------------------------------
timeout 120 "$bin/dpfetch" --url "$url/changing/teapot.dps" --reconnect --timeout 90 -q 2> "$tmp/changed.err" &
bg_pid=$!
check "changed: node requests running" node_requests_running
stop_nginx TERM
cp "$www/sphere8.dps" "$www/changing/new.dps" && mv "$www/changing/new.dps" "$www/changing/teapot.dps"
NGINX_PORT=$fixed_port
check "changed: nginx starts again" start_nginx "$tmp/nginx" "@$tmp/nginx.conf.in"
unset NGINX_PORT
wait "$bg_pid"
status=$?
bg_pid=
check "changed: exit 1 (status $status)" test "$status" -eq 1
check "changed: named" grep -q "the store changed on the server" "$tmp/changed.err"

echo "$pass passed, $failures failed"
test "$failures" -eq 0
