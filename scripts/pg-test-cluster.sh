#!/usr/bin/env bash
# A throwaway PostgreSQL cluster for the lab store tests (tests/labstore): its own directory, its own
# Unix socket in that directory and its own TCP port on 127.0.0.1, so it never touches a system cluster
# (Debian's default one on 5432 included) and several can run side by side.
#
#   pg-test-cluster.sh start DIR           initdb into DIR/data (first time), start, print the shell exports
#   pg-test-cluster.sh stop DIR            fast shutdown (nothing to do when it is not running)
#   pg-test-cluster.sh stop-immediate DIR  pg_ctl stop -m immediate: what a server crash looks like
#   pg-test-cluster.sh restart DIR         start again after a stop, on the same port (crash recovery)
#   pg-test-cluster.sh env DIR             print the shell exports again (they are in DIR/env)
#
#   eval "$(bash scripts/pg-test-cluster.sh start /tmp/rrf-pg)"
#
# exports RRF_TEST_LAB_STORE (the superuser rrf_ci over the socket in DIR, trust authentication),
# RRF_TEST_LAB_STORE_TCP (127.0.0.1, scram-sha-256 password authentication: the tests of libpq's password
# file), RRF_TEST_LAB_STORE_REQUIRED=1 (without a server the lab store tests fail instead of skipping),
# and RRF_TEST_PG_CLUSTER / RRF_TEST_PG_DIR (the fault tests run "$RRF_TEST_PG_CLUSTER stop-immediate
# $RRF_TEST_PG_DIR", then restart). Only the exports go to stdout; everything else goes to stderr.
#
# PostgreSQL refuses to run as root: run as root (CI), the server runs as the system user rrf-pgtest
# (created if missing) and DIR is handed to it; run as anyone else, it runs as that user. DIR must be
# reachable by that user (anything under /tmp is) and short enough for a socket path.
#
# Small and fast, as a throwaway test cluster may be: fsync=off and full_page_writes=off (an
# operating-system crash could lose or corrupt it; a server crash, which is what stop-immediate
# simulates, still recovers from the WAL), shared_buffers=16MB, max_connections=100. And
# synchronous_commit=off, as a lab may configure its server for speed: a server crash then loses the
# last commits it acknowledged, unless a session asks for synchronous_commit=on, which the lab store
# client does (pg_backend.cpp) and the fault tests check.
set -euo pipefail

readonly first_port=55432 port_tries=100 server_user=rrf-pgtest superuser=rrf_ci

die() {
  echo "pg-test-cluster: $*" >&2
  exit 1
}

usage() {
  echo "usage: $0 start|stop|stop-immediate|restart|env DIR" >&2
  exit 2
}

[ $# -eq 2 ] || usage
action=$1
dir_arg=$2
[[ $dir_arg =~ ^[A-Za-z0-9/._+-]+$ ]] || die "DIR '$dir_arg': use letters, digits and / . _ + - only (it goes into conninfo strings)"

script_path="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)/$(basename "${BASH_SOURCE[0]}")"

# Single-quoted for a shell.
shell_quote() {
  local s=${1//\'/\'\\\'\'}
  printf "'%s'" "$s"
}

pg_bindir() {
  local d
  d=$(find /usr/lib/postgresql -mindepth 2 -maxdepth 2 -type d -name bin 2>/dev/null | sort -V | tail -n 1 || true)
  if [ -n "$d" ] && [ -x "$d/initdb" ]; then
    echo "$d"
    return
  fi
  if command -v pg_config >/dev/null; then
    d=$(pg_config --bindir)
    if [ -x "$d/initdb" ]; then
      echo "$d"
      return
    fi
  fi
  die "no PostgreSQL server found (/usr/lib/postgresql/*/bin or pg_config --bindir): scripts/setup-deps.sh installs it"
}

# Runs a command as the server's user, in DIR (the caller's working directory may be closed to it).
as_server() {
  if [ "$(id -u)" -ne 0 ]; then
    (cd "$dir" && "$@")
  elif [ "$use_runuser" = 1 ]; then
    (cd "$dir" && runuser -u "$server_user" -- "$@")
  else
    (cd "$dir" && setpriv --reuid="$server_user" --regid="$(id -g "$server_user")" --init-groups -- "$@")
  fi
}

prepare_user() {
  use_runuser=0
  [ "$(id -u)" -eq 0 ] || return 0
  if ! id -u "$server_user" >/dev/null 2>&1; then
    echo "pg-test-cluster: creating the system user $server_user (the test server's owner)" >&2
    useradd --system --no-create-home --shell /usr/sbin/nologin "$server_user" \
      || id -u "$server_user" >/dev/null 2>&1 || die "could not create the user $server_user"
  fi
  if command -v runuser >/dev/null && (cd / && runuser -u "$server_user" -- true) 2>/dev/null; then
    use_runuser=1
  fi
}

is_running() {
  [ -f "$data/PG_VERSION" ] && as_server "$bindir/pg_ctl" status -D "$data" >/dev/null 2>&1
}

port_in_use() {
  # Something accepts connections there (the connect fails at once when nothing listens).
  (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null
}

wait_ready() {
  local i
  for ((i = 0; i < 120; i++)); do
    if "$bindir/pg_isready" -q -h "$dir" -p "$port" -U "$superuser" -d postgres; then
      return 0
    fi
    sleep 0.25
  done
  tail -n 20 "$dir/server.log" >&2 || true
  die "the server in $dir does not accept connections on port $port"
}

# pg_ctl start; on failure the part of the log this attempt wrote is left in $start_log.
try_start() {
  local lines=0
  [ -f "$dir/server.log" ] && lines=$(wc -l <"$dir/server.log")
  if as_server "$bindir/pg_ctl" start -w -t 60 -D "$data" -l "$dir/server.log" >&2; then
    return 0
  fi
  start_log=$(tail -n +"$((lines + 1))" "$dir/server.log" 2>/dev/null || true)
  return 1
}

write_env() {
  local cluster="bash $script_path"
  [[ $script_path =~ ^[A-Za-z0-9/._+-]+$ ]] || cluster="bash $(shell_quote "$script_path")"
  {
    echo "export RRF_TEST_LAB_STORE=$(shell_quote "host=$dir port=$port user=$superuser dbname=postgres")"
    echo "export RRF_TEST_LAB_STORE_TCP=$(shell_quote "host=127.0.0.1 port=$port dbname=postgres")"
    echo "export RRF_TEST_LAB_STORE_REQUIRED=1"
    echo "export RRF_TEST_PG_CLUSTER=$(shell_quote "$cluster")"
    echo "export RRF_TEST_PG_DIR=$(shell_quote "$dir")"
  } >"$dir/env.tmp"
  chmod 0644 "$dir/env.tmp"
  mv -f "$dir/env.tmp" "$dir/env"
}

init_cluster() {
  echo "pg-test-cluster: initdb in $data" >&2
  as_server "$bindir/initdb" -D "$data" -U "$superuser" --auth-local=trust --auth-host=scram-sha-256 \
    -E UTF8 --locale=C --no-sync --no-instructions >&2
  cat >>"$data/postgresql.conf" <<EOF

# scripts/pg-test-cluster.sh: a throwaway test cluster, small and fast.
listen_addresses = '127.0.0.1'
unix_socket_directories = '$dir'
unix_socket_permissions = 0777
max_connections = 100
shared_buffers = 16MB
# No fsync: an operating-system crash could lose this cluster, a server crash still recovers.
fsync = off
# Acknowledged commits may be lost in a server crash unless the session sets it on (see above).
synchronous_commit = off
full_page_writes = off
max_wal_size = 256MB
password_encryption = 'scram-sha-256'
timezone = 'UTC'
log_timezone = 'UTC'
include_if_exists = 'rrf_port.conf'
EOF
}

start() {
  mkdir -p "$dir_arg"
  dir=$(cd "$dir_arg" && pwd -P)
  data="$dir/data"
  bindir=$(pg_bindir)
  prepare_user
  # The socket path (DIR/.s.PGSQL.PORT) must fit in sockaddr_un (107 bytes).
  [ ${#dir} -le 90 ] || die "DIR '$dir' is too long for a Unix socket path"
  if [ "$(id -u)" -eq 0 ]; then
    chown "$server_user:" "$dir"
    chmod 0755 "$dir"
    as_server test -w "$dir" || die "$server_user cannot reach $dir (choose a DIR under /tmp)"
  fi

  if [ ! -f "$data/PG_VERSION" ]; then
    init_cluster
  fi

  if is_running; then
    port=$(cat "$dir/port")
    echo "pg-test-cluster: already running in $dir on port $port" >&2
  else
    local p started=0
    for ((p = first_port; p < first_port + port_tries; p++)); do
      port_in_use "$p" && continue
      echo "port = $p" >"$data/rrf_port.conf"
      [ "$(id -u)" -ne 0 ] || chown "$server_user:" "$data/rrf_port.conf"
      if try_start; then
        started=1
        break
      fi
      if grep -q -e "could not bind" -e "Address already in use" -e "could not create any TCP/IP sockets" <<<"$start_log"; then
        continue  # taken meanwhile by someone else: the next port
      fi
      echo "$start_log" >&2
      die "the server in $dir did not start"
    done
    [ "$started" = 1 ] || die "no free port in $first_port..$((first_port + port_tries - 1))"
    port=$p
    echo "$port" >"$dir/port"
  fi
  wait_ready
  write_env
  echo "pg-test-cluster: running in $dir (socket $dir/.s.PGSQL.$port, 127.0.0.1:$port)" >&2
  cat "$dir/env"
}

existing() {
  [ -d "$dir_arg" ] || die "no cluster in $dir_arg"
  dir=$(cd "$dir_arg" && pwd -P)
  data="$dir/data"
  [ -f "$data/PG_VERSION" ] || die "no cluster in $dir ($data/PG_VERSION is missing)"
  bindir=$(pg_bindir)
  prepare_user
  port=$(cat "$dir/port" 2>/dev/null) || die "no port recorded in $dir/port"
}

stop() {
  local mode=$1
  if [ ! -f "$dir_arg/data/PG_VERSION" ]; then
    echo "pg-test-cluster: no cluster in $dir_arg, nothing to stop" >&2
    return 0
  fi
  existing
  if ! is_running; then
    echo "pg-test-cluster: the server in $dir is not running" >&2
    return 0
  fi
  as_server "$bindir/pg_ctl" stop -w -t 60 -D "$data" -m "$mode" >&2
}

restart() {
  existing
  if is_running; then
    echo "pg-test-cluster: already running in $dir on port $port" >&2
  else
    try_start || {
      echo "$start_log" >&2
      die "the server in $dir did not start again on port $port"
    }
  fi
  wait_ready
}

case $action in
  start) start ;;
  stop) stop fast ;;
  stop-immediate) stop immediate ;;
  restart) restart ;;
  env)
    [ -f "$dir_arg/env" ] || die "no cluster started in $dir_arg ($dir_arg/env is missing)"
    cat "$dir_arg/env"
    ;;
  *) usage ;;
esac
