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
# freeze_when_pending PID PORT: SIGSTOPs the client PID once bytes from the server on PORT wait
#   unread in its socket (its stream has begun and it has stopped reading: a client that never
#   reads). Up to 500 tries, letting it run 2 ms between them; returns 1 (PID left running) if
#   that never happened.
freeze_when_pending() {
  local pid=$1 port=$2 pending
  for _ in $(seq 1 500); do
    kill -STOP "$pid"
    pending=$(ss -tnpH state established "( dport = :$port )" | grep "pid=$pid," | awk '{s += $1} END {print s + 0}')
    [ "$pending" -gt 0 ] && return 0
    kill -CONT "$pid"
    sleep 0.002
  done
  return 1
}
