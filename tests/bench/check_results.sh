#!/usr/bin/env bash
# Runs `dpbench --paper --quick` into a temporary folder and checks its output:
# every CSV has one row per setting of the quick run, every row as many cells as
# the header, no empty or non-finite cell, and the plots and summary exist.
# A check of the results' shape, not of their speed.
# Usage: tests/bench/check_results.sh BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/bin/dpbench" --paper --quick --out "$out"

fail=0
# expect FILE ROWS: the quick run's settings (3 models x 2; dp + 3 splat paths; 3 splat paths;
# 2 epsilons x 5 paths; 3 dpq bounds x 5 paths).
expect() {
  local f=$out/$1 rows=$2
  [ -s "$f" ] || { echo "FAIL $1: missing or empty"; fail=1; return; }
  awk -F, -v want="$rows" -v name="$1" '
    NR == 1 { cols = NF; next }
    { n++
      if (NF != cols) { printf "FAIL %s row %d: %d cells, header has %d\n", name, n, NF, cols; bad = 1 }
      for (i = 1; i <= NF; i++)
        if ($i == "" || tolower($i) ~ /^[-+]?(nan|inf|infinity)$/) { printf "FAIL %s row %d cell %d: \"%s\"\n", name, n, i, $i; bad = 1 } }
    END { if (want >= 0 && n != want) { printf "FAIL %s: %d rows, expected %d\n", name, n, want; bad = 1 }
          if (n == 0) { printf "FAIL %s: no rows\n", name; bad = 1 }
          exit bad }' "$f" || fail=1
}
expect table1.csv 6
expect table2_test1.csv 5
expect table2_test2.csv 3
expect sweep.csv 10
expect sweep_dpq.csv 15
# Test 2 stops at the first density that reaches dp, so its row count varies; each (path, grid) once.
expect table2_steps.csv -1
dups=$(tail -n +2 "$out/table2_steps.csv" | cut -d, -f1,2 | sort | uniq -d)
[ -z "$dups" ] || { echo "FAIL table2_steps.csv: repeated settings: $dups"; fail=1; }
for f in sweep_time.png sweep_bytes.png sweep_dpq.png sweep.gp summary.md run.json; do
  [ -s "$out/$f" ] || { echo "FAIL $f: missing or empty"; fail=1; }
done
[ $fail = 0 ] && echo "bench results: all checks passed"
exit $fail
