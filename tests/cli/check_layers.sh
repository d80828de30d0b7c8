#!/usr/bin/env bash
# The libraries depend on each other one way (lib/CMakeLists.txt): every
# <dp/X.hpp> a library, the protocol or the server library includes must
# belong to itself or to a library below it. Fails naming the file and the header.
#   check_layers.sh SOURCE_DIR
set -u
src=$1
. "$(dirname "$0")/../lib/check.sh"
declare -A below=(
  [core]="core"
  [surface]="core surface"
  [mesh]="core surface simplify mesh"
  [simplify]="core surface simplify"
  [store]="core store"
  [codec]="core store codec"
  [builder]="core surface simplify store codec builder"
  [protocol]="core store protocol"
  [server]="core store protocol"
)
# owner HEADER: the library whose include/dp/ holds it.
owner() {
  local h=$1 d
  for d in "$src"/lib/*/include/dp; do [ -f "$d/$h" ] && { basename "$(dirname "$(dirname "$d")")"; return; }; done
  [ -f "$src/protocol/include/dp/$h" ] && echo protocol
}
layer_ok() {
  local layer=$1 dir=$2 f h o ok=0
  while IFS= read -r f; do
    while IFS= read -r h; do
      o=$(owner "$h")
      [ -z "$o" ] && continue
      if [[ " ${below[$layer]} " != *" $o "* ]]; then
        echo "  ${f#$src/} includes <dp/$h> of $o, above $layer" >&2
        ok=1
      fi
    done < <(sed -n 's/^#include <dp\/\([a-z_/]*\.hpp\)>.*/\1/p' "$f")
  done < <(find "$dir" -name '*.[ch]pp' ! -name builtin_teapot.cpp ! -name main.cpp)
  return $ok
}
for layer in core surface mesh simplify store codec builder; do
  check "lib/$layer includes only ${below[$layer]}" layer_ok "$layer" "$src/lib/$layer"
done
check "protocol includes only ${below[protocol]}" layer_ok protocol "$src/protocol"
# The server library (all of server/ but the program's main.cpp and the built-in
# teapot's catalog, which builds a store) serves stores without evaluating surfaces.
[ -d "$src/server" ] && check "server (dp_server) includes only ${below[server]}" layer_ok server "$src/server"
# libcurl belongs to the client's HTTP source (client/net, dp_http) alone: no
# library, nor the protocol, nor the server includes it (the server links no curl).
curl_free() { ! grep -rlE '#include <curl/' "$@" 2> /dev/null | grep -q .; }
check "no curl in lib/, protocol/ or server/" curl_free "$src/lib" "$src/protocol" "$src/server"
# The check itself (skipped in that nested run): a header of a higher layer is caught.
if [ -z "${DP_LAYERS_SELF_TEST:-}" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/lib/store/src" "$tmp/lib/codec/include/dp" "$tmp/lib/store/include/dp"
  touch "$tmp/lib/codec/include/dp/codec.hpp"
  echo "#include <dp/codec.hpp>" > "$tmp/lib/store/src/x.cpp"
  DP_LAYERS_SELF_TEST=1 timeout 60 bash "$0" "$tmp" > "$tmp/out.txt" 2>&1
  check "the check catches an upward include" test $? -ne 0
  check "and names it" grep -q "lib/store/src/x.cpp includes <dp/codec.hpp> of codec, above store" "$tmp/out.txt"
fi

echo "layers: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
