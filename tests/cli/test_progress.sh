#!/usr/bin/env bash
# dpbuild's progress: on a terminal (a pseudo-terminal from script(1)) a bar
# per stage redrawn in place, with percentage and ETA; into a pipe plain
# lines, one per stage step and one "done" per stage; -q prints nothing;
# the store is the same whichever way progress went.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/../lib/check.sh"

# One level: three stages. The default hierarchy samples node by node inside its simplify stage.
timeout 120 "$bin/dpbuild" teapot --grid 40 --levels 1 -o "$tmp/one.dps" 2> "$tmp/one.txt"
check "plain, one level: exit 0" test $? -eq 0
for stage in sample simplify encode; do
  check "plain, one level: $stage done" grep -Eq "^dpbuild: $stage 100% \(done in [0-9:]+ s?\)$" "$tmp/one.txt"
done
check "plain, one level: stages in order" bash -c 'grep -o "^dpbuild: [a-z]* 100%" "$1" | tr "\n" " " | grep -q "sample 100% dpbuild: simplify 100% dpbuild: encode 100%"' _ "$tmp/one.txt"
timeout 120 "$bin/dpbuild" teapot --grid 40 -o "$tmp/plain.dps" 2> "$tmp/plain.txt"
check "plain: exit 0" test $? -eq 0
for stage in simplify encode; do
  check "plain: $stage done" grep -Eq "^dpbuild: $stage 100% \(done in [0-9:]+ s?\)$" "$tmp/plain.txt"
done
check "plain: no carriage returns or escapes" bash -c '! grep -q $'"'"'[\r\033]'"'"' "$1"' _ "$tmp/plain.txt"
check "plain: stages in order" bash -c 'grep -o "^dpbuild: [a-z]* 100%" "$1" | tr "\n" " " | grep -q "simplify 100% dpbuild: encode 100%"' _ "$tmp/plain.txt"
check "plain: the levels reported" grep -Eq "^dpbuild: [0-9]+ levels built node by node" "$tmp/plain.txt"

TERM=xterm timeout 120 script -qec "'$bin/dpbuild' teapot --grid 40 -o '$tmp/tty.dps'" /dev/null > "$tmp/tty.txt"
check "terminal: exit 0" test $? -eq 0
check "terminal: redrawn in place" grep -q $'\r' "$tmp/tty.txt"
check "terminal: a bar per stage" grep -Eq 'simplify \[#+\.*\] +[0-9]+%' "$tmp/tty.txt"
check "terminal: simplify ends at 100%" grep -Eq 'simplify \[#{30}\] 100%  done in' "$tmp/tty.txt"

timeout 120 "$bin/dpbuild" teapot --grid 40 -o "$tmp/quiet.dps" -q 2> "$tmp/quiet.txt"
check "-q: exit 0" test $? -eq 0
check "-q: nothing on stderr" test ! -s "$tmp/quiet.txt"
check "same store whatever the progress" bash -c 'cmp -s "$1" "$2" && cmp -s "$1" "$3"' _ "$tmp/plain.dps" "$tmp/tty.dps" "$tmp/quiet.dps"

echo "dpbuild progress: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
