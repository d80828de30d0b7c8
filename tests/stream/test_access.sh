#!/usr/bin/env bash
# Access control through the real binaries on loopback: dpserve with TLS (a
# certificate signed by a CA this test makes with openssl) and an access
# token. The right client streams the same picture, pixel for pixel, as a
# plain-TCP client of a plain server over the same store, and its copy equals
# the store byte for byte; a missing or wrong token, a plain client on the TLS
# port, a TLS client on the plain port, a certificate the client does not
# trust and a host name the certificate does not name are each refused with a
# named error and exit status 1. The token appears in no log.
set -u
bin=$1
tmp=$(mktemp -d)
. "$(dirname "$0")/../../scripts/lib/dpserve.sh"
. "$(dirname "$0")/../lib/check.sh"
. "$(dirname "$0")/../lib/tls.sh"
plain_pid= tls_pid=
cleanup() {
  local p
  for p in $plain_pid $tls_pid; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
size=320x240

# A CA, a server certificate it signs for IP 127.0.0.1 only, and another CA the client may wrongly trust.
check "openssl: test certificates" make_test_certs "$tmp"
token=tok-$RANDOM$RANDOM-access
printf '%s\n' "$token" > "$tmp/token"
printf 'not-%s\n' "$token" > "$tmp/wrong"

mkdir -p "$tmp/root"
check "dpbuild teapot" timeout 120 "$bin/dpbuild" teapot -o "$tmp/root/teapot.dps" --grid 30 -q
check "plain dpserve starts" start_server "$bin" "$tmp/plain.log" --root "$tmp/root" --idle-timeout 10
plain_pid=$server_pid plain_port=$port
check "TLS dpserve starts" start_server "$bin" "$tmp/tls.log" --root "$tmp/root" --idle-timeout 10 \
  --tls-cert "$tmp/server.pem" --tls-key "$tmp/server.key" --token-file "$tmp/token"
tls_pid=$server_pid tls_port=$port
server_pid=
check "TLS server says so" grep -q "TLS on 127.0.0.1:$tls_port" "$tmp/tls.log"
tls=(--tls --ca "$tmp/ca.pem")

# The right client: the same picture and the same bytes as over plain TCP.
check "dpview plain exit 0" timeout 60 "$bin/dpview" --connect "127.0.0.1:$plain_port" --model teapot --headless \
  --size $size --out "$tmp/plain.png" --timeout 30
check "dpview TLS + token exit 0" timeout 60 "$bin/dpview" --connect "127.0.0.1:$tls_port" --model teapot --headless \
  --size $size --out "$tmp/tls.png" --timeout 30 "${tls[@]}" --token-file "$tmp/token"
check "TLS picture equals plain, same PNG bytes" cmp "$tmp/tls.png" "$tmp/plain.png"
timeout 120 "$bin/dpcompare" "$tmp/tls.png" "$tmp/plain.png" --json > "$tmp/cmp.json"
check "TLS picture equals plain: max_abs_interior 0" test "$(json_field "$tmp/cmp.json" max_abs_interior)" = 0
check "dpfetch TLS + token -o exit 0" timeout 60 "$bin/dpfetch" "127.0.0.1:$tls_port" teapot -o "$tmp/copy.dps" \
  "${tls[@]}" --token-file "$tmp/token" --stats "$tmp/tls.json" -q
check "TLS copy equals the store byte for byte" cmp "$tmp/copy.dps" "$tmp/root/teapot.dps"
check "dpfetch plain -o exit 0" timeout 60 "$bin/dpfetch" "127.0.0.1:$plain_port" teapot -o "$tmp/plain.dps" -q
check "plain copy equals the store byte for byte" cmp "$tmp/plain.dps" "$tmp/root/teapot.dps"

# Refusals, each named, exit status 1.
expect_fail "no token: unauthorized" 1 "server error unauthorized .*needs an access token" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot "${tls[@]}" -q
expect_fail "wrong token: unauthorized" 1 "server error unauthorized .*wrong access token" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot "${tls[@]}" --token-file "$tmp/wrong" -q
expect_fail "dpview, wrong token: unauthorized" 1 "unauthorized .*wrong access token" \
  "$bin/dpview" --connect "127.0.0.1:$tls_port" --model teapot --headless --size $size --out "$tmp/no.png" \
  --timeout 30 "${tls[@]}" --token-file "$tmp/wrong"
check "refused dpview wrote no picture" test ! -e "$tmp/no.png"
expect_fail "plain client on the TLS port: tls_required" 1 "server error tls_required .*this port takes TLS" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot --token-file "$tmp/token" -q
expect_fail "TLS client on the plain port: handshake refused" 1 "TLS handshake with 127.0.0.1:$plain_port failed" \
  "$bin/dpfetch" "127.0.0.1:$plain_port" teapot "${tls[@]}" -q
expect_fail "certificate of an untrusted CA refused" 1 \
  "certificate verify failed.*\(unable to get local issuer certificate\)" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot --tls --ca "$tmp/other.pem" --token-file "$tmp/token" -q
expect_fail "certificate not trusted by the system store refused" 1 "certificate verify failed" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot --tls --token-file "$tmp/token" -q
if getent hosts localhost > /dev/null; then
  expect_fail "a host name the certificate does not name refused" 1 "certificate verify failed.*\(hostname mismatch\)" \
    "$bin/dpfetch" "localhost:$tls_port" teapot "${tls[@]}" --token-file "$tmp/token" -q
fi
expect_fail "--ca without --tls" 1 "--ca needs --tls" "$bin/dpfetch" "127.0.0.1:$tls_port" teapot --ca "$tmp/ca.pem" -q
expect_fail "empty token file" 1 "holds no token" \
  "$bin/dpfetch" "127.0.0.1:$tls_port" teapot "${tls[@]}" --token-file /dev/null -q
expect_fail "dpserve: key not matching the certificate" 1 "TLS key .*other.key.*(key values mismatch|does not match the certificate)" \
  "$bin/dpserve" --root "$tmp/root" --port 0 --tls-cert "$tmp/server.pem" --tls-key "$tmp/other.key"
expect_fail "dpserve: certificate without key" 1 "--tls-cert and --tls-key go together" \
  "$bin/dpserve" --root "$tmp/root" --port 0 --tls-cert "$tmp/server.pem"

# The server's side of it: the refusals logged by name, and the token in no log and no client message.
kill -TERM "$tls_pid"
wait "$tls_pid" # bounded: start_server runs it under timeout
check "TLS server exits 0 on SIGTERM" test $? -eq 0
tls_pid=
check "log: unauthorized sessions ($(grep -c 'ended: unauthorized' "$tmp/tls.log"))" \
  test "$(grep -c 'ended: unauthorized' "$tmp/tls.log")" -ge 3
check "log: the plain client named" grep -q "ended: tls_required" "$tmp/tls.log"
check "log: failed handshakes named" grep -q "ended: TLS handshake failed" "$tmp/tls.log"
check "log: complete sessions (2)" test "$(grep -c 'ended: client bye: complete' "$tmp/tls.log")" -eq 2
check "the token in no log ($(cat "$tmp"/*.log | grep -cF -- "$token") lines)" \
  test "$(cat "$tmp"/*.log | grep -cF -- "$token")" -eq 0

echo "access: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
