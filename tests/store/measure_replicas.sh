#!/usr/bin/env bash
# Measures brdfmapd --store postgres with 1, 2 and 3 replicas on one database (not run by CI):
#  * throughput: JOBS small fits posted at once (round-robin over the replicas), timed from the
#    first acknowledgement to the last result written (the database's clock);
#  * queue latency on an idle service: one fit at a time, the time from its acknowledgement
#    (created_at) to its claim by a worker (started_at), also the database's clock.
# Each replica runs one worker. The fits are the tests' cheapest (a small CSV table, draft
# quality, 4x4 components); on a machine with fewer cores than replicas the replicas share
# the cores, which bounds the speed-up.
#
# Usage: tests/store/measure_replicas.sh BUILD_DIR [JOBS]   (JOBS default 120)
set -euo pipefail
build_dir=$(cd "${1:?usage: $0 BUILD_DIR [JOBS]}" && pwd)
n_fits=${2:-120}
bindir=${BRDFMAP_PG_BINDIR:-/usr/lib/postgresql/15/bin}
brdfmapd="$build_dir/server/daemon/brdfmapd"
query='quality=draft&M=4&N=4&max_outer_iterations=2'

dir=$(mktemp -d /tmp/brdfmap-measure-XXXXXX)
as_owner=()
if [ "$(id -u)" = 0 ]; then
  chown nobody "$dir"
  as_owner=(runuser -u nobody --)
fi
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  (cd "$dir" && "${as_owner[@]}" "$bindir/pg_ctl" -D "$dir/data" -m fast -w stop > /dev/null 2>&1) || true
  rm -rf "$dir"
}
trap cleanup EXIT

(cd "$dir" && "${as_owner[@]}" "$bindir/initdb" -D "$dir/data" -U brdfmap -A trust -E UTF8 \
  --no-locale > "$dir/initdb.log")
printf "listen_addresses = ''\nunix_socket_directories = '%s'\n" "$dir" >> "$dir/data/postgresql.conf"
(cd "$dir" && "${as_owner[@]}" "$bindir/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w start > /dev/null)
sql() { psql -h "$dir" -U brdfmap -d "$1" -Atq -c "$2"; }

# The table the tests use (tests/hostile/daemon_process.h small_csv_table), written here.
python3 - > "$dir/table.csv" <<'PY'
import math
print("theta_i,phi_i,theta_o,phi_o,r,g,b")
for ti in range(0, 76, 15):
    for pi_ in range(0, 360, 45):
        for to in range(0, 76, 15):
            for po in range(0, 360, 45):
                a, b, c, d = (math.radians(x) for x in (ti, pi_, to, po))
                hx = math.sin(a) * math.cos(b) + math.sin(c) * math.cos(d)
                hy = math.sin(a) * math.sin(b) + math.sin(c) * math.sin(d)
                hz = math.cos(a) + math.cos(c)
                th = math.atan2(math.hypot(hx, hy), hz)
                w = math.radians(12.0)
                v = 0.2 / math.pi + 4.0 * math.exp(-th * th / (2 * w * w))
                print(f"{ti},{pi_},{to},{po},{v},{v},{v}")
PY

start_replicas() {  # N DATABASE -> ports in $ports
  ports=()
  echo "host=$dir user=brdfmap dbname=$2" > "$dir/url-$2"
  for i in $(seq 1 "$1"); do
    "$brdfmapd" --store postgres --database-url-file "$dir/url-$2" --port 0 --workers 1 \
      --queue-size 100000 --replica-id "r$i" --log-level warn > "$dir/out-$2-$i" 2> "$dir/log-$2-$i" &
    pids+=($!)
    for _ in $(seq 1 100); do
      port=$(sed -n 's/^brdfmapd listening on http:\/\/127.0.0.1:\([0-9]*\).*/\1/p' "$dir/out-$2-$i")
      [ -n "$port" ] && break
      sleep 0.1
    done
    [ -n "$port" ] || { echo "replica $i did not start" >&2; cat "$dir/log-$2-$i" >&2; exit 1; }
    ports+=("$port")
  done
}
stop_replicas() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  pids=()
}
post() {  # PORT
  curl -fsS -o /dev/null -H 'Content-Type: text/csv' --data-binary @"$dir/table.csv" \
    "http://127.0.0.1:$1/v1/fits?$query"
}
wait_done() {  # DATABASE
  until [ "$(sql "$1" "SELECT count(*) FROM jobs WHERE status IN ('queued','running')")" = 0 ]; do
    sleep 0.1
  done
}

echo "| replicas | fits | wall time (s) | fits per second | queue latency, idle: median / max (ms) |"
echo "| --- | --- | --- | --- | --- |"
for n in 1 2 3; do
  db="measure$n"
  sql postgres "CREATE DATABASE $db"
  start_replicas "$n" "$db"
  # Queue latency on an idle service: 20 fits one after the other.
  for k in $(seq 1 20); do
    post "${ports[$(( k % n ))]}"
    wait_done "$db"
  done
  latency=$(sql "$db" "SELECT round(percentile_cont(0.5) WITHIN GROUP (ORDER BY ms)::numeric, 1) || ' / ' || round(max(ms)::numeric, 1) FROM (SELECT extract(epoch FROM started_at - created_at) * 1000 AS ms FROM jobs) l")
  sql "$db" "DELETE FROM jobs" > /dev/null
  # Throughput: every fit posted at once, over the replicas.
  posts=()
  for k in $(seq 1 "$n_fits"); do
    post "${ports[$(( k % n ))]}" &
    posts+=($!)
  done
  for p in "${posts[@]}"; do wait "$p"; done
  wait_done "$db"
  read -r fits wall < <(sql "$db" "SELECT count(*), extract(epoch FROM max(finished_at) - min(created_at)) FROM jobs WHERE status = 'succeeded'" | tr '|' ' ')
  rate=$(python3 -c "print(f'{$fits / $wall:.1f}')")
  printf "| %d | %d | %.1f | %s | %s |\n" "$n" "$fits" "$wall" "$rate" "$latency"
  stop_replicas
done
echo
echo "machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
