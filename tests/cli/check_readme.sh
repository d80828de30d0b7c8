#!/usr/bin/env bash
# Every figure in README.md that names a command is what that command gives.
#   tests/cli/check_readme.sh BIN_DIR [SOURCE_DIR] [README]
#
# The headline table: each row is `| figure | value | command |`, the command in
# backticks. Every number in the value cell is compared, in order, with the list the
# row's entry in `headline` below computes:
#   exact STRING     counts, bytes and rounded ratios: the README must print STRING
#                    (thousands separators ignored);
#   near VALUE TOL   PSNRs: the README's number within TOL of the measured VALUE.
# Rows whose figures are times (s, ms, fps) must say "(one run)" in the figure cell
# and are not rerun; rows from `dpbench --paper` (minutes) are checked against the
# files that command wrote under bench/results/. A row without an entry, an entry
# without its row, a figure cell with a digit in it or a row without a command fails.
#
# Figures elsewhere in README (defaults, the caption, the ports): the `prose` entries
# below, each (name, command as shown, pattern in README with one capture, pattern in the
# command's output with one capture, command), compared exactly. Last, every file README
# links to must exist.
#
# Cheap commands only (under a minute on 2 cores): five dpbuild runs of the teapot,
# dpinfo --holes, a loopback dpserve + dpfetch, two headless dpview renders and the
# raw-against-dpq render test. Without the GL client (DP_BUILD_CLIENT=OFF) the rows
# that render are skipped, and say so.
set -u
bin=$(cd "${1:?usage: check_readme.sh BIN_DIR [SOURCE_DIR] [README]}" && pwd)
src=$(cd "${2:-$(dirname "$0")/../..}" && pwd)
readme=${3:-$src/README.md}
[ -r "$readme" ] || { echo "FAIL: cannot read $readme"; exit 1; }
readme=$(cd "$(dirname "$readme")" && pwd)/$(basename "$readme") # the checks run in a temporary folder
tmp=$(mktemp -d)
. "$src/scripts/lib/dpserve.sh"
trap 'stop_server TERM > /dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
. "$src/tests/lib/check.sh"

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { pass=$((pass + 1)); }
# The numbers of a text, one a line, thousands separators removed.
numbers() { grep -oE -- '-?[0-9][0-9,]*(\.[0-9]+)?(e[-+]?[0-9]+)?' <<< "$1" | tr -d ,; }
fmt() { awk -v f="$1" -v x="$2" 'BEGIN { printf f, x }'; }
div() { awk -v a="$1" -v b="$2" -v f="$3" 'BEGIN { printf f, a / b }'; }
have_gl() { [ -x "$bin/dpview" ] && [ -x "$bin/dpcompare" ] && [ -x "$bin/dp_render_tests" ]; }

# ---- the headline table, parsed --------------------------------------------
# rows: "figure<TAB>value<TAB>command" for each data row of the table under "## Headline figures".
awk '/^## Headline figures/ { on = 1; next } on && /^## / { exit }
     on && /^\|/ { n++; if (n > 2) print }' "$readme" |
  sed -e 's/^| *//' -e 's/ *|$//' -e 's/ *| */\t/g' > "$tmp/rows.tsv"
[ -s "$tmp/rows.tsv" ] || { echo "FAIL: no table under '## Headline figures' in $readme"; exit 1; }

# ---- the measurements (cheap commands) -------------------------------------
cd "$tmp" || exit 1
json() { json_field "$1" "$2"; }
timeout 300 "$bin/dpbuild" teapot -o t.dps --json -q > t.json || fail "dpbuild teapot -o t.dps --json exited $?"
timeout 300 "$bin/dpinfo" t.dps --holes teapot --json > holes.json || fail "dpinfo t.dps --holes teapot exited $?"
timeout 300 "$bin/dpbuild" teapot --levels 1 -o one.dps --json -q > one.json || fail "dpbuild teapot --levels 1 exited $?"
for c in raw draco meshopt; do
  timeout 300 "$bin/dpbuild" teapot --codec "$c" -o "$c.dps" -q || fail "dpbuild teapot --codec $c exited $?"
done
mkdir -p root && cp t.dps root/teapot.dps
if start_server "$bin" serve.log --root root; then
  timeout 60 "$bin/dpfetch" "127.0.0.1:$port" teapot --stats fetch.json -q || fail "dpfetch exited $?"
  stop_server TERM > /dev/null 2>&1 || true
else
  fail "dpserve did not start: $(cat serve.log)"
fi
if have_gl; then
  timeout 120 "$bin/dpview" --store t.dps --headless --out dp.png > /dev/null 2>&1 || fail "dpview --store t.dps exited $?"
  timeout 120 "$bin/dpview" --store t.dps --shading reference --headless --out reference.png > /dev/null 2>&1 ||
    fail "dpview --shading reference exited $?"
  timeout 60 "$bin/dpcompare" dp.png reference.png --json > compare.json || fail "dpcompare exited $?"
  timeout 120 "$bin/dp_render_tests" --gtest_filter='*SimplifiedTeapotInRawAndDpq*' > render.txt 2>&1 ||
    fail "dp_render_tests --gtest_filter='*SimplifiedTeapotInRawAndDpq*' failed"
fi
dps=$(json t.json dps) sampled=$(json t.json sampled_dps) bytes=$(json t.json bytes)
# The hierarchy's levels, coarse to fine (their DP counts), and the DPs of all of them.
level_dps=$(sed -n 's/.*"levels":\[\([0-9,]*\)\].*/\1/p' t.json | tr , ' ')
level_count=$(wc -w <<< "$level_dps") all_dps=$(awk '{ s = 0; for (i = 1; i <= NF; i++) s += $i; print s }' <<< "$level_dps")
one_bytes=$(json one.json bytes)
size() { stat -c %s "$1" 2>/dev/null || echo 0; }
csv() { # csv FILE KEY_COLUMN KEY VALUE_COLUMN [KEY2_COLUMN KEY2]: a cell of bench/results/FILE
  awk -F, -v kc="$2" -v k="$3" -v vc="$4" -v k2c="${5:-}" -v k2="${6:-}" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col[kc] == k && (k2c == "" || $col[k2c] == k2) { print $col[vc]; exit }' "$src/bench/results/$1"
}
# The largest |raw - dpq| PSNR over the views the render test prints, foreground and interior.
raw_dpq_gap() {
  awk '/^(raw|dpq) [a-z-]+: psnr_foreground/ {
         sub(":", "", $2); fg[$1, $2] = $4; in_[$1, $2] = $6; views[$2] = 1 }
       END { m = -1; for (v in views) { d = fg["raw", v] - fg["dpq", v]; if (d < 0) d = -d; if (d > m) m = d
                                         d = in_["raw", v] - in_["dpq", v]; if (d < 0) d = -d; if (d > m) m = d }
             if (m >= 0) printf "%.2f", m }' render.txt
}

# ---- headline: one entry a row (figure cell -> expected numbers, in order) --
# Prints the expectations, one a line; "skip REASON" when it cannot be measured here.
headline() {
  case "$1" in
  "DPs sampled / stored")
    echo "exact $sampled"; echo "exact $dps"; echo "exact $(div "$sampled" "$dps" %.1f)"
    echo "exact 25713" ;; # the paper's count (Kalaiah & Varshney, section 10 of docs/dp-method.md)
  "points of the true surface left uncovered")
    echo "exact $(json holes.json holes_uncovered)"; echo "exact $(json holes.json holes_samples)" ;;
  "store size")
    echo "exact $bytes"; echo "exact $level_count"; echo "exact $all_dps"; echo "exact $(div "$bytes" "$all_dps" %.2f)"
    echo "exact $(div "$bytes" "$one_bytes" %.2f)"; echo "exact $one_bytes"; echo "exact $((sampled * 62))" ;;
  "same DPs in raw / Draco / meshopt")
    for c in raw draco meshopt; do echo "exact $(div "$(size "$c.dps")" "$all_dps" %.2f)"; done ;;
  "bytes on the wire for the whole model")
    echo "exact $(json fetch.json bytes_received)" ;;
  "PSNR against the exact surface, foreground / interior")
    # scripts/demo streams the store to dpview; --store draws the same pixels (tests/stream/test_view_stream.sh).
    have_gl || { echo "skip no GL client in $bin"; return; }
    echo "near $(fmt %.2f "$(json compare.json psnr_foreground)") 0.1"
    echo "near $(fmt %.2f "$(json compare.json psnr_interior)") 0.1" ;;
  "PSNR lost to dpq against raw, worst of three views")
    have_gl || { echo "skip no GL client in $bin"; return; }
    echo "near $(raw_dpq_gap) 0.005" ;;
  "at the paper's density: dp / best splat (ellipse)")
    echo "exact $(fmt %.2f "$(csv table2_test1.csv path dp psnr)")"
    echo "exact $(fmt %.2f "$(csv table2_test1.csv path ellipse psnr)")"
    echo "exact $(csv table2_test1.csv path dp primitives)" ;;
  "fps simplified / unsimplified, diffuse (one run)")
    local s u
    s=$(csv table1.csv model teapot fps_diffuse simplified yes) u=$(csv table1.csv model teapot fps_diffuse simplified no)
    echo "exact $s"; echo "exact $u"; echo "exact $(div "$s" "$u" %.1f)"
    echo "exact 5.87" ;; # the paper's ratio
  "time to the complete picture over loopback through the demo's rate limit (one run)")
    echo "time" ;;
  *) echo "none" ;;
  esac
}

entries=("DPs sampled / stored" "points of the true surface left uncovered" "store size"
  "same DPs in raw / Draco / meshopt" "bytes on the wire for the whole model"
  "PSNR against the exact surface, foreground / interior" "PSNR lost to dpq against raw, worst of three views"
  "at the paper's density: dp / best splat (ellipse)" "fps simplified / unsimplified, diffuse (one run)"
  "time to the complete picture over loopback through the demo's rate limit (one run)")
for e in "${entries[@]}"; do
  cut -f1 "$tmp/rows.tsv" | grep -qxF -- "$e" || fail "README headline table has no row '$e' (tests/cli/check_readme.sh checks it)"
done

while IFS=$'\t' read -r figure value command; do
  what="README figure '$figure' ($command)"
  case "$command" in *'`'*'`'*) ;; *) fail "$what: no command in backticks"; continue ;; esac
  case "$figure" in *[0-9]*) fail "$what: a number in the figure cell is not checked; move it to the value"; continue ;; esac
  mapfile -t expect < <(headline "$figure")
  case "${expect[0]}" in
  none) fail "$what: no entry in tests/cli/check_readme.sh"; continue ;;
  skip*) echo "SKIP: $what: ${expect[0]#skip }"; continue ;;
  time)
    case "$figure" in *"(one run)"*) ok ;; *) fail "$what: a time must say '(one run)'" ;; esac
    continue ;;
  esac
  # A figure cell without "(one run)" must not hold times.
  if ! grep -qF "(one run)" <<< "$figure" && grep -qE '[0-9] ?(s|ms|fps)\b' <<< "$value"; then
    fail "$what: '$value' looks like a time; label the figure '(one run)'"; continue
  fi
  mapfile -t got < <(numbers "$value")
  if [ "${#got[@]}" -ne "${#expect[@]}" ]; then
    fail "$what: '$value' has ${#got[@]} numbers, the check expects ${#expect[@]}"; continue
  fi
  row_ok=1
  for i in "${!expect[@]}"; do
    read -r kind want tol <<< "${expect[$i]}"
    if [ -z "$want" ]; then
      fail "$what: number $((i + 1)) ('${got[$i]}') could not be measured"; row_ok=0
    elif [ "$kind" = exact ] && [ "${got[$i]}" != "$want" ]; then
      fail "$what: number $((i + 1)) is ${got[$i]} in README, the command gives $want"; row_ok=0
    elif [ "$kind" = near ] && ! awk -v a="${got[$i]}" -v b="$want" -v t="$tol" 'BEGIN { d = a - b; exit !(d <= t && -d <= t) }'; then
      fail "$what: number $((i + 1)) is ${got[$i]} in README, the command gives $want (tolerance $tol)"; row_ok=0
    fi
  done
  [ "$row_ok" = 1 ] && ok
done < "$tmp/rows.tsv"

# ---- figures elsewhere in README --------------------------------------------
# prose NAME SHOWN README_ERE OUTPUT_ERE COMMAND...: the first capture of README_ERE in
# README equals the first capture of OUTPUT_ERE in COMMAND's output (separators ignored);
# SHOWN is the command as a failure names it.
prose() {
  local name=$1 shown=$2 in_readme=$3 in_output=$4; shift 4
  local want got d=$'\001' # sed's delimiter: in no pattern
  want=$(grep -oE -- "$in_readme" "$readme" | head -n 1 | sed -E "s$d$in_readme$d\1$d" | tr -d ', ')
  got=$(timeout 60 "$@" 2>&1 | grep -oE -- "$in_output" | head -n 1 | sed -E "s$d$in_output$d\1$d")
  if [ -z "$want" ]; then fail "README figure '$name': pattern '$in_readme' not found in README"
  elif [ "$want" != "$got" ]; then fail "README figure '$name' is $want in README, \`$shown\` gives ${got:-nothing}"
  else ok; fi
}
prose "caption: stored DPs" "dpbuild teapot -o t.dps --json" "teapot's ([0-9,]+) stored DPs" '"dps":([0-9]+)' cat t.json
prose "headline: default grid" "dpbuild teapot -o t.dps --json" 'defaults \(grid ([0-9]+)' '"grid":([0-9]+)' cat t.json
prose "headline: default epsilon" "dpbuild teapot -o t.dps --json" 'defaults \(grid [0-9]+, epsilon ([0-9.]+)' '"epsilon":([0-9.]+)' cat t.json
prose "tools: dpbuild --grid default" "dpbuild --help" '`--grid N` \(([0-9]+)\)' '--grid INT:INT in \[[0-9 -]+\]=([0-9]+)' "$bin/dpbuild" --help
prose "tools: dpbuild --epsilon default" "dpbuild --help" '`--epsilon E` \(([0-9.]+)\)' '--epsilon FLOAT=([0-9.]+)' "$bin/dpbuild" --help
prose "tools: dpserve --port default" "dpserve --help" '`--port P` \(([0-9]+)' '--port UINT=([0-9]+)' "$bin/dpserve" --help
prose "quick start: dpserve's port" "dpserve --help" '127\.0\.0\.1:([0-9]+) teapot' '--port UINT=([0-9]+)' "$bin/dpserve" --help
prose "the two commands: fuzz seconds in ctest" "tests/CMakeLists.txt: scripts/fuzz N" 'with a ([0-9]+) s libFuzzer run' 'scripts/fuzz ([0-9]+)' cat "$src/tests/CMakeLists.txt"
if have_gl; then
  prose "headline: image size" "dpview --help" '^The teapot at .*, ([0-9]+ x [0-9]+),' '--size TEXT=([0-9]+x[0-9]+)' "$bin/dpview" --help
fi

# Every file README links to exists (anchors and web addresses aside).
for link in $(grep -oE '\]\([^)#]+' "$readme" | sed 's/^](//' | grep -v '^https\?:'); do
  if [ -e "$(dirname "$readme")/$link" ]; then ok; else fail "README links to $link, which does not exist"; fi
done

echo "readme figures: $pass passed, $failures failed"
test "$failures" -eq 0
