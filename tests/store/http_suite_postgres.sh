#!/usr/bin/env bash
# The HTTP suite (test_service_http) against brdfmapd --store postgres: the same requests and
# the same expected answers as against the embedded store. Starts a throw-away PostgreSQL
# cluster (as `nobody` when run as root: PostgreSQL refuses root) on a unix socket in a
# temporary folder, one replica on it, runs the suite, and removes everything.
#
# Usage: tests/store/http_suite_postgres.sh BUILD_DIR
set -euo pipefail
build_dir=$(cd "${1:?usage: $0 BUILD_DIR}" && pwd)
bindir=${BRDFMAP_PG_BINDIR:-/usr/lib/postgresql/15/bin}
[ -x "$bindir/initdb" ] || { echo "no $bindir/initdb: install postgresql-15" >&2; exit 1; }

dir=$(mktemp -d /tmp/brdfmap-http-pg-XXXXXX)
as_owner=()
if [ "$(id -u)" = 0 ]; then
  chown nobody "$dir"
  as_owner=(runuser -u nobody --)
fi
daemon_pid=
cleanup() {
  [ -n "$daemon_pid" ] && kill "$daemon_pid" 2>/dev/null && wait "$daemon_pid" 2>/dev/null || true
  (cd "$dir" && "${as_owner[@]}" "$bindir/pg_ctl" -D "$dir/data" -m fast -w stop > /dev/null 2>&1) || true
  rm -rf "$dir"
}
trap cleanup EXIT

(cd "$dir" && "${as_owner[@]}" "$bindir/initdb" -D "$dir/data" -U brdfmap -A trust -E UTF8 \
  --no-locale --no-sync > "$dir/initdb.log")
printf "listen_addresses = ''\nunix_socket_directories = '%s'\nfsync = off\n" "$dir" \
  >> "$dir/data/postgresql.conf"
(cd "$dir" && "${as_owner[@]}" "$bindir/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w start > /dev/null)
echo "host=$dir user=brdfmap dbname=postgres" > "$dir/database-url"

"$build_dir/server/daemon/brdfmapd" --store postgres --database-url-file "$dir/database-url" \
  --port 0 --workers 2 --log-level warn > "$dir/daemon.out" 2> "$dir/daemon.log" &
daemon_pid=$!
port=
for _ in $(seq 1 100); do
  port=$(sed -n 's/^brdfmapd listening on http:\/\/127.0.0.1:\([0-9]*\).*/\1/p' "$dir/daemon.out")
  [ -n "$port" ] && break
  kill -0 "$daemon_pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$port" ]; then
  echo "brdfmapd --store postgres did not start:" >&2
  cat "$dir/daemon.log" >&2
  exit 1
fi
status=0
BRDFMAP_TEST_URL="http://127.0.0.1:$port" "$build_dir/tests/server/test_service_http" || status=$?
# The replica stops gracefully on SIGTERM (exit 0; a sanitizer build's report fails it too).
kill -TERM "$daemon_pid"
daemon_status=0
wait "$daemon_pid" || daemon_status=$?
daemon_pid=
if [ "$daemon_status" != 0 ] || grep -q "Sanitizer" "$dir/daemon.log"; then
  echo "brdfmapd --store postgres exited with $daemon_status after SIGTERM" >&2
  status=1
fi
if [ "$status" != 0 ]; then
  echo "--- brdfmapd log ---" >&2
  tail -50 "$dir/daemon.log" >&2
fi
exit "$status"
