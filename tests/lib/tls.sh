# Sourced by the tests and benchmarks that run dpserve with TLS.
# make_test_certs DIR: with openssl, a CA (DIR/ca.pem, ca.key), a server certificate it signs for
#   IP 127.0.0.1 only (DIR/server.pem, server.key) and another CA a client may wrongly trust
#   (DIR/other.pem, other.key); P-256 keys, valid 2 days. Returns 1 naming the step that failed.
make_test_certs() {
  local dir=$1 ec=(-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes)
  ossl() { timeout 30 openssl "$@" > /dev/null 2>&1 || { echo "make_test_certs: openssl $1 failed" >&2; return 1; }; }
  ossl req -x509 "${ec[@]}" -keyout "$dir/ca.key" -out "$dir/ca.pem" -days 2 -subj "/CN=dpstream test CA" &&
    ossl req -x509 "${ec[@]}" -keyout "$dir/other.key" -out "$dir/other.pem" -days 2 -subj "/CN=another CA" &&
    ossl req "${ec[@]}" -keyout "$dir/server.key" -out "$dir/server.csr" -subj "/CN=dpserve test" &&
    printf 'subjectAltName=IP:127.0.0.1\n' > "$dir/san.cnf" &&
    ossl x509 -req -in "$dir/server.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca.key" -CAcreateserial \
      -out "$dir/server.pem" -days 2 -extfile "$dir/san.cnf"
}
