# Sourced by scripts and tests that run Debian's nginx on loopback as a normal user.
# start_nginx DIR CONFIG: writes DIR/nginx.conf and starts nginx (-p DIR, daemon off, one
#   worker) in the background on a free loopback port (NGINX_PORT, when set, instead); sets
#   nginx_pid and nginx_port. CONFIG is the text after the main context (an `http { }` and/or a
#   `stream { }` block), or @FILE to read it from FILE, in which:
#     @PORT@        the port to listen on (listen 127.0.0.1:@PORT@;)
#     @DIR@         DIR
#     @HTTP_TEMPS@  access log and temporary paths inside DIR (put it in the http block: nginx
#                   refuses to start when its compiled-in paths under /var/lib/nginx are not writable)
#   A CONFIG with a stream block gets the stream module loaded. Returns 1 (log in DIR/error.log)
#   when nginx does not accept connections within 10 s; a port taken meanwhile is retried.
# stop_nginx [SIGNAL]: TERM (default: fast shutdown, connections closed) or QUIT (graceful) to
#   that nginx, waits for it; returns its exit status. Safe to call when none runs (an exit trap).
nginx_pid=
nginx_port=
nginx_free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
start_nginx() {
  local dir=$1 config=$2 attempt body
  [ "${config:0:1}" = @ ] && config=$(cat "${config:1}")
  mkdir -p "$dir/tmp"
  for attempt in 1 2 3 4 5; do
    nginx_port=${NGINX_PORT:-$(nginx_free_port)}
    body=${config//@PORT@/$nginx_port}
    body=${body//@HTTP_TEMPS@/access_log $dir/access.log; client_body_temp_path $dir/tmp/body; proxy_temp_path $dir/tmp/proxy; fastcgi_temp_path $dir/tmp/fastcgi; uwsgi_temp_path $dir/tmp/uwsgi; scgi_temp_path $dir/tmp/scgi;}
    body=${body//@DIR@/$dir}
    {
      [[ "$body" == *"stream {"* ]] && echo "load_module /usr/lib/nginx/modules/ngx_stream_module.so;"
      # As root the workers would switch to `nobody`, who cannot read a mktemp -d folder: stay this user.
      [ "$(id -u)" = 0 ] && echo "user root;"
      echo "daemon off; master_process on; worker_processes 1; pid $dir/nginx.pid; error_log $dir/error.log;"
      echo "events { worker_connections 4096; }"
      echo "$body"
    } > "$dir/nginx.conf"
    # timeout bounds nginx's life should a stop fail (TERM first: a KILLed master leaves its worker).
    timeout -k 5 "${DP_NGINX_LIFETIME:-300}" /usr/sbin/nginx -p "$dir" -c "$dir/nginx.conf" -e "$dir/error.log" \
      > "$dir/stdout.log" 2>&1 &
    nginx_pid=$!
    local i
    for i in $(seq 1 100); do
      if (exec 3<> "/dev/tcp/127.0.0.1/$nginx_port") 2> /dev/null; then return 0; fi
      kill -0 "$nginx_pid" 2> /dev/null || break
      sleep 0.1
    done
    stop_nginx TERM > /dev/null 2>&1
    [ -n "${NGINX_PORT:-}" ] && return 1 # a fixed port: retrying another cannot help
    grep -q "Address already in use" "$dir/error.log" 2> /dev/null || return 1
  done
  return 1
}
stop_nginx() {
  [ -n "$nginx_pid" ] || return 0
  kill -"${1:-TERM}" "$nginx_pid" 2> /dev/null
  local status=0
  wait "$nginx_pid" || status=$?
  nginx_pid=
  return $status
}
