#!/usr/bin/env bash
# Same-run A/B of two dp_bench_sampling binaries (say one built from main in a
# second build directory, and this tree's): runs them alternately REPS times
# and prints, per run, the process CPU time, the wall time and DPs per CPU
# second and per wall second. CPU time is the figure to compare on a shared
# machine, where wall time waits for the cores.
# Usage: tests/bench/sampling_ab.sh OLD_BENCH NEW_BENCH [FILTER] [REPS]
#   FILTER default 'threads:1' (DP_THREADS=1 is set for those), REPS 3.
set -euo pipefail
old=$1 new=$2 filter=${3:-threads:1} reps=${4:-3}
for r in $(seq "$reps"); do
  for which in old new; do
    bench=$old
    [ "$which" = new ] && bench=$new
    DP_THREADS=${DP_THREADS:-1} "$bench" --benchmark_filter="$filter" --benchmark_format=json 2>/dev/null |
      python3 -c "
import json, sys
for b in json.load(sys.stdin)['benchmarks']:
    cpu, wall = b['cpu_time'] / 1e3, b['real_time'] / 1e3  # ms -> s
    print(f\"$which {b['name'].split('/process_time')[0]} cpu_s={cpu:.3f} wall_s={wall:.3f}\"
          f\" M_dp_per_cpu_s={b['dps'] / cpu / 1e6:.2f} M_dp_per_wall_s={b['dps'] / wall / 1e6:.2f}\")"
  done
done
