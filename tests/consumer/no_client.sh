#!/usr/bin/env bash
# -DDP_BUILD_CLIENT=OFF: the server and tools configure and build without
# the OpenGL client, and link no GL, EGL or GLFW library.
#   no_client.sh SOURCE_DIR
set -euo pipefail
src=$1
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib/check.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

timeout 120 cmake -S "$src" -B "$tmp/build" -DDP_BUILD_CLIENT=OFF -DDP_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Debug \
  > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
timeout 900 cmake --build "$tmp/build" -j "$(nproc)" --target dpserve dpbuild dpinfo dpfetch \
  > "$tmp/build.log" 2>&1 || { tail -40 "$tmp/build.log"; exit 1; }
check "no dpview target" bash -c '! grep -q "dpview" "$1/Makefile"' _ "$tmp/build"
for exe in dpserve dpbuild dpinfo dpfetch; do
  check "$exe built" test -x "$tmp/build/bin/$exe"
  check "$exe links no GL, EGL or GLFW" bash -c '! ldd "$1" | grep -Eiq "libGL|libEGL|libOpenGL|glfw|epoxy"' _ "$tmp/build/bin/$exe"
done
check "dpbuild runs" timeout 60 "$tmp/build/bin/dpbuild" sphere8 --grid 8 -o "$tmp/s.dps" -q
check "dpinfo verifies it" timeout 60 "$tmp/build/bin/dpinfo" "$tmp/s.dps" --verify

echo "$pass passed, $failures failed"
test "$failures" -eq 0
