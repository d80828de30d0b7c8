# Sourced by scripts and tests that run their own nginx (never the system's
# service) as the calling user.
# start_nginx CONFDIR: runs nginx on CONFDIR/nginx.conf with CONFDIR as its prefix, in the
#   foreground of a background job (daemon off), its pid file CONFDIR/nginx.pid and its error
#   log CONFDIR/error.log given on the command line (so the configuration must not set daemon,
#   pid or error_log). Returns 0 once nginx listens (it writes the pid file after binding),
#   1 if it exits first or is not up within 10 s; sets nginx_pid.
# stop_nginx: stops that nginx (SIGQUIT: it finishes open connections; after 10 s SIGKILL to its
#   whole process group, master and workers), waits, returns its exit status.
nginx_pid=
start_nginx() {
  local dir=$1
  rm -f "$dir/nginx.pid"
  # timeout bounds its life should a stop fail (DP_NGINX_LIFETIME seconds, 300 by default),
  # passes SIGQUIT on, and leads a process group of its own holding nginx's master and workers.
  timeout -s KILL "${DP_NGINX_LIFETIME:-300}" /usr/sbin/nginx -p "$dir" -c "$dir/nginx.conf" -e "$dir/error.log" \
    -g "daemon off; pid $dir/nginx.pid;" > "$dir/nginx.out" 2>&1 &
  nginx_pid=$!
  for _ in $(seq 1 100); do
    [ -s "$dir/nginx.pid" ] && return 0
    kill -0 "$nginx_pid" 2>/dev/null || { wait "$nginx_pid" 2>/dev/null; nginx_pid=; return 1; }
    sleep 0.1
  done
  return 1
}
stop_nginx() {
  [ -n "$nginx_pid" ] || return 0
  local status=0 pid=$nginx_pid
  nginx_pid=
  # The signal goes to timeout, which passes it on to nginx.
  kill -QUIT "$pid" 2>/dev/null
  ( sleep 10; kill -KILL -- -"$pid" 2>/dev/null ) > /dev/null 2>&1 &
  local killer=$!
  wait "$pid" || status=$?
  kill "$killer" 2>/dev/null
  wait "$killer" 2>/dev/null
  return $status
}
