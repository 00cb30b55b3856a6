#!/usr/bin/env bash
# Container test: builds docker/Dockerfile with podman as docs/service.md (containers) describes
# (no registry: a debootstrap base image, a private CONTAINERS_CONF, --format docker
# so HEALTHCHECK is kept, --network=host), runs the image on 127.0.0.1, and runs the same HTTP
# suite (test_service_http) against it; then checks the healthcheck, the non-root user,
# kill -9 persistence of the data volume and a clean SIGTERM stop.
#
# Usage: tests/container/run.sh [BUILD_DIR]   (BUILD_DIR holds tests/server/test_service_http;
# default ./build). Run as root. State (base image rootfs, config) lives in
# BRDFMAP_CONTAINER_STATE (default /var/tmp/brdfmap-container); images stay in podman's store,
# so a second run reuses the base image and the build cache.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=$(realpath "${1:-$root/build}")
suite="$build_dir/tests/server/test_service_http"
[ -x "$suite" ] || { echo "run.sh: $suite not built" >&2; exit 1; }
state=${BRDFMAP_CONTAINER_STATE:-/var/tmp/brdfmap-container}
mkdir -p "$state"
started=$(date +%s)
say() { echo "[container $(($(date +%s) - started))s] $*"; }

export CONTAINERS_CONF="$state/containers.conf"
cat > "$CONTAINERS_CONF" <<'CONF'
[containers]
default_ulimits = ["nofile=1024:1024", "nproc=1024:1024"]
[engine]
runtime = "runc"
CONF

# The Debian mirror this machine already uses (deb822 sources or the classic list).
debian_mirror() {
  local uri=""
  if [ -f /etc/apt/sources.list.d/debian.sources ]; then
    uri=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources)
  fi
  if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
    uri=$(awk '$1 == "deb" && $0 !~ /security/ {for (i = 2; i <= NF; i++) if ($i ~ /^(http|https|file):/) {print $i; exit}}' /etc/apt/sources.list)
  fi
  echo "${uri:-http://deb.debian.org/debian}"
}

# Lint the Dockerfile (dockerfile-utils exits 1 on errors), installed once from npm.
tools=${BRDFMAP_TOOLS_DIR:-/var/tmp/brdfmap-tools}
if [ ! -x "$tools/node_modules/.bin/dockerfile-utils" ]; then
  npm install --prefix "$tools" --no-audit --no-fund --loglevel=error dockerfile-utils@0.16.3
fi
"$tools/node_modules/.bin/dockerfile-utils" lint "$root/docker/Dockerfile"

base=localhost/bookworm-min
if ! podman image exists "$base"; then
  mirror=$(debian_mirror)
  say "debootstrap bookworm from $mirror"
  rm -rf "$state/rootfs"
  debootstrap --variant=minbase bookworm "$state/rootfs" "$mirror" > "$state/debootstrap.log" 2>&1 ||
    { tail -20 "$state/debootstrap.log" >&2; exit 1; }
  tar -C "$state/rootfs" -c . | podman import - "$base" > /dev/null
  rm -rf "$state/rootfs"
fi

image=localhost/brdfmapd:test
say "podman build"
podman build --format docker --network=host --build-arg BASE_IMAGE="$base" \
  -f "$root/docker/Dockerfile" -t "$image" "$root" > "$state/build.log" 2>&1 ||
  { tail -40 "$state/build.log" >&2; exit 1; }
say "image built"

# The image keeps its HEALTHCHECK and runs as the non-root user.
health=$(podman image inspect --format '{{json .Config.Healthcheck}}' "$image")
case "$health" in *readyz*) ;; *) echo "no HEALTHCHECK in the image: $health" >&2; exit 1 ;; esac
user=$(podman image inspect --format '{{.Config.User}}' "$image")
[ "$user" = "brdfmap" ] || { echo "the image runs as '$user', expected brdfmap" >&2; exit 1; }

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
token=$(head -c 18 /dev/urandom | od -An -tx1 | tr -d ' \n')
name="brdfmapd-test-$$"
volume="brdfmap-test-data-$$"
cleanup() {
  podman rm -f "$name" > /dev/null 2>&1 || true
  podman volume rm -f "$volume" > /dev/null 2>&1 || true
}
trap cleanup EXIT
podman volume create "$volume" > /dev/null
# Host network (STACK.md): the port and the loopback address come from the environment, so
# the image's HEALTHCHECK (which reads BRDFMAP_PORT) probes the same port.
run_container() {
  # --health-interval disable: no systemd timer here; the check is run by hand below.
  podman run -d --name "$name" --network=host --health-interval disable -v "$volume:/var/lib/brdfmap" \
    -e BRDFMAP_HOST=127.0.0.1 -e BRDFMAP_PORT="$port" -e BRDFMAP_TOKEN="$token" \
    -e BRDFMAP_WORKERS=2 "$image" > /dev/null
}
wait_ready() {
  for _ in $(seq 1 300); do
    curl -fsS "http://127.0.0.1:$port/readyz" > /dev/null 2>&1 && return 0
    sleep 0.2
  done
  podman logs "$name" >&2 || true
  echo "the container did not become ready" >&2
  return 1
}
run_container
wait_ready
say "container ready on 127.0.0.1:$port"

# The token guards the API inside the container too.
status=$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$port/v1/fits")
[ "$status" = 401 ] || { echo "expected 401 without the token, got $status" >&2; exit 1; }

BRDFMAP_TEST_URL="http://127.0.0.1:$port" BRDFMAP_TEST_TOKEN="$token" "$suite"
say "HTTP suite passed against the container"

podman healthcheck run "$name" || { echo "the HEALTHCHECK failed" >&2; exit 1; }
count_fits() {
  curl -fsS -H "Authorization: Bearer $token" "http://127.0.0.1:$port/v1/fits?status=succeeded" |
    python3 -c 'import json, sys; print(len(json.load(sys.stdin)["fits"]))'
}
before=$(count_fits)
[ "$before" -ge 1 ] || { echo "no succeeded fit left in the container" >&2; exit 1; }

# kill -9 and start again on the same volume: every finished fit is still served.
podman kill --signal KILL "$name" > /dev/null
podman start "$name" > /dev/null
wait_ready
after=$(count_fits)
[ "$after" = "$before" ] || { echo "fits after kill -9: $after, before: $before" >&2; exit 1; }
say "kill -9 persistence: $after succeeded fits served again"

# SIGTERM stops cleanly (exit code 0) within the grace period.
podman stop --time 30 "$name" > /dev/null
code=$(podman inspect --format '{{.State.ExitCode}}' "$name")
[ "$code" = 0 ] || { echo "exit code after SIGTERM: $code" >&2; podman logs "$name" | tail -20 >&2; exit 1; }
if podman logs "$name" 2>&1 | grep -q "$token"; then echo "the token appears in the log" >&2; exit 1; fi
say "container test passed"
