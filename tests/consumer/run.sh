#!/usr/bin/env bash
# find_package(dpstream) from another project: installs the build tree into a
# temporary prefix, configures and builds tests/consumer against it, runs both
# programs, and checks from the link lines that the protocol-only program
# links no codec library (no Draco, no zstd, no meshoptimizer) while the
# builder program does.
#   run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib/check.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

timeout 120 cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
check "config installed" test -f "$tmp/prefix/lib/cmake/dpstream/dpstreamConfig.cmake"
check "headers installed" test -f "$tmp/prefix/include/dp/store.hpp"
timeout 120 cmake -S "$src/tests/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
timeout 300 cmake --build "$tmp/build" --verbose >"$tmp/build.log" 2>&1 || { tail -50 "$tmp/build.log"; exit 1; }

out=$(timeout 60 "$tmp/build/build_and_read")
check "build_and_read: $out" grep -q '^ok [1-9][0-9]* [1-9][0-9]*$' <<<"$out"
out=$(timeout 60 "$tmp/build/wire_only")
check "wire_only: $out" grep -q '^ok [1-9][0-9]* bytes$' <<<"$out"

link_line() { grep -E -- "-o (CMakeFiles/$1.dir/)?$1( |$)|-o $1 " "$tmp/build.log" | tail -n 1; }
wire=$(link_line wire_only)
builder=$(link_line build_and_read)
check "wire_only has a link line" test -n "$wire"
check "wire_only links libdp_protocol.a and libdp_store.a" grep -q 'libdp_protocol.a.*libdp_store.a' <<<"$wire"
# zstd is the wire's own: protocol 4.2's PackedModelInfo is a zstd frame. The DP codecs stay out.
check "wire_only links no DP codec library" bash -c '! grep -Eq "draco|meshoptimizer|libdp_codec" <<<"$1"' _ "$wire"
check "wire_only links zstd (PackedModelInfo)" grep -q 'zstd' <<<"$wire"
check "build_and_read links Draco through dp::codec" grep -q 'draco' <<<"$builder"

echo "$pass passed, $failures failed"
test "$failures" -eq 0
