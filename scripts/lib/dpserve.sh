# Sourced by scripts and tests that run a dpserve on loopback.
# start_server BIN LOG ARGS...: starts BIN/dpserve on DP_SERVER_PORT (default 0: a free port) with
#   ARGS; sets server_pid and port.
# stop_server SIGNAL: sends it to that server, waits, returns the server's exit status.
server_pid=
port=
start_server() {
  local bin=$1 log=$2; shift 2
  local ready=$log.stdout
  # timeout bounds the server's life should a stop fail, and passes SIGINT / SIGTERM on to it.
  # DP_SERVER_LIFETIME=0 runs dpserve itself, for callers that SIGKILL it or read its /proc entry.
  local run=(timeout -s KILL "${DP_SERVER_LIFETIME:-120}" "$bin/dpserve")
  [ "${DP_SERVER_LIFETIME:-120}" = 0 ] && run=("$bin/dpserve")
  # Emptied here, not by the child's redirection: a previous server's line must not be read as this one's.
  : > "$ready"
  "${run[@]}" --bind 127.0.0.1 --port "${DP_SERVER_PORT:-0}" "$@" > "$ready" 2> "$log" &
  server_pid=$!
  port=
  for _ in $(seq 1 300); do # up to 30 s (the built-in teapot is sampled on first start)
    port=$(sed -n 's/^listening on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$ready")
    [ -n "$port" ] && return 0
    kill -0 "$server_pid" 2>/dev/null || return 1
    sleep 0.1
  done
  return 1
}
stop_server() {
  [ -n "$server_pid" ] || return 0
  kill -"$1" "$server_pid" 2>/dev/null
  local status=0
  wait "$server_pid" || status=$?
  server_pid=
  return $status
}
# freeze_when_pending PID PORT [MIN_BYTES]: SIGSTOPs the client PID once at least MIN_BYTES
#   (default 1) from the server on PORT wait unread in its socket (its stream has begun and it
#   has stopped reading: a client that never reads; a MIN_BYTES above the Welcome and ModelInfo,
#   a few KB, means chunk data is flowing). Up to 500 tries, letting it run 2 ms between them;
#   returns 1 (PID left running) if that never happened.
freeze_when_pending() {
  local pid=$1 port=$2 min=${3:-1} pending
  for _ in $(seq 1 500); do
    kill -STOP "$pid"
    pending=$(ss -tnpH state established "( dport = :$port )" | grep "pid=$pid," | awk '{s += $1} END {print s + 0}')
    [ "$pending" -ge "$min" ] && return 0
    kill -CONT "$pid"
    sleep 0.002
  done
  return 1
}
# slow_client_runs BIN MODEL RUNS DIR: against the server started last, RUNS times each and
#   interleaved (machine noise drifts), 8 dpfetch clients of MODEL without, then with one more
#   client frozen mid-stream (freeze_when_pending: it never reads). Prints a line per run:
#   "RUN FROZEN MEDIAN_SECONDS SERVER_RSS_KIB" (FROZEN 0 or 1; the 8 clients' median completion
#   time; the server's RSS after them). Returns 1 when a fetch fails or no client could be frozen.
#   frozen_pid names the frozen client while there is one: an exit trap should SIGKILL it (a
#   stopped process never times out).
frozen_pid=
slow_client_runs() {
  local bin=$1 model=$2 runs=$3 dir=$4 r frozen status=0
  for r in $(seq 1 "$runs"); do
    for frozen in 0 1; do
      if [ "$frozen" = 1 ]; then
        "$bin/dpfetch" "127.0.0.1:$port" "$model" --timeout 300 -q &
        frozen_pid=$!
        freeze_when_pending "$frozen_pid" "$port" || status=1
      fi
      timeout 150 "$bin/dpfetch" "127.0.0.1:$port" "$model" --clients 8 --timeout 120 --stats "$dir/slow.json" -q || status=1
      # The 8 completed while the frozen one stayed stopped (state T): the server never waited on it.
      if [ -n "$frozen_pid" ] && [ "$(ps -o stat= -p "$frozen_pid" | cut -c1)" != T ]; then
        echo "slow_client_runs: the frozen client was not stopped throughout run $r" >&2
        status=1
      fi
      echo "$r $frozen $(sed -n 's/.*"seconds_to_complete_median": *\([0-9.e+-]*\).*/\1/p' "$dir/slow.json")" \
        "$(awk '$1 == "VmRSS:" {print $2}' "/proc/$server_pid/status")"
      if [ -n "$frozen_pid" ]; then
        kill -KILL "$frozen_pid" 2>/dev/null || true
        wait "$frozen_pid" 2>/dev/null || true
        frozen_pid=
      fi
      [ "$status" = 0 ] || return 1
    done
  done
}
