#!/usr/bin/env bash
# Set-up time (issue 13): the README's first command, run on a fresh clone of the committed
# tree, timed from the clone to the daemon's first 200 on /readyz. Packages are installed
# already (the command's `bash .ci/install-deps` then finds nothing to do), nothing is cached:
# the clone has no build directory. Writes FRAGMENTS/setup.md with the goal line.
# Usage: bash bench/setup_time.sh FRAGMENTS_DIR
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
FRAGMENTS=${1:?usage: bash bench/setup_time.sh FRAGMENTS_DIR}
GOAL_SECONDS=240
LIMIT_SECONDS=1200
WORK=$(mktemp -d)
DAEMON_PID=""
cleanup() {
  if [[ -n "$DAEMON_PID" ]]; then kill "$DAEMON_PID" 2>/dev/null || true; wait "$DAEMON_PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

# The command as the README states it (the one line that starts with the dependency script),
# on a free port instead of 8080 so a running daemon is not disturbed.
COMMAND=$(grep -m1 '^bash .ci/install-deps && cmake' "$ROOT/README.md")
if [[ -z "$COMMAND" ]]; then echo "setup_time: the README's first command was not found" >&2; exit 1; fi
PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
COMMAND=${COMMAND//--port 8080/--port $PORT}

START=$(date +%s.%N)
git clone -q "$ROOT" "$WORK/clone"
(cd "$WORK/clone" && exec bash -c "$COMMAND") > "$WORK/setup.log" 2>&1 &
DAEMON_PID=$!
READY=""
while :; do
  if curl -fsS -o /dev/null "http://127.0.0.1:$PORT/readyz" 2>/dev/null; then READY=$(date +%s.%N); break; fi
  if ! kill -0 "$DAEMON_PID" 2>/dev/null; then break; fi
  if (( $(date +%s) - ${START%.*} > LIMIT_SECONDS )); then break; fi
  sleep 0.5
done
COMMIT=$(git -C "$ROOT" rev-parse --short HEAD)
{
  echo "## Set-up time"
  echo
  echo "The README's first command (\`$COMMAND\`, port changed) on a fresh \`git clone\` of commit $COMMIT, packages installed, nothing cached; timed from the clone to the first 200 answer of \`GET /readyz\`. It builds the targets \`brdfmap\` and \`brdfmapd\` only."
  echo
  if [[ -n "$READY" ]]; then
    SECONDS_TAKEN=$(python3 -c "print(round($READY - $START, 1))")
    VERDICT=$(python3 -c "print('met' if $READY - $START <= $GOAL_SECONDS else 'MISSED')")
    echo "Goal (issue 13): daemon answers /readyz within $GOAL_SECONDS s of a fresh clone: $SECONDS_TAKEN s, **$VERDICT**."
  else
    echo "Goal (issue 13): daemon answers /readyz within $GOAL_SECONDS s of a fresh clone: not ready after the command ended or $LIMIT_SECONDS s, **MISSED** (last lines of its output below)."
    echo
    echo '```'
    tail -n 15 "$WORK/setup.log"
    echo '```'
  fi
  echo
} > "$FRAGMENTS/setup.md"
cat "$FRAGMENTS/setup.md" >&2
