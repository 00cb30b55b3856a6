#!/usr/bin/env bash
# Runs the README's curl walkthrough (the sh block after "<!-- walkthrough -->" in the service
# section) exactly as written, against a brdfmapd started here on a free loopback port, and
# checks what it produced. Usage: walkthrough.sh BRDFMAPD BRDFMAP_CLI
set -euo pipefail
daemon=$(realpath "$1")
cli=$(realpath "$2")
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/brdfmap-walkthrough-XXXXXX)
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

# The block between the marker and the closing fence.
awk '/<!-- walkthrough -->/{found=1; next} found && /^```sh/{inside=1; next}
     inside && /^```/{exit} inside{print}' "$root/README.md" > "$work/walkthrough.sh"
[ -s "$work/walkthrough.sh" ] || { echo "README.md has no walkthrough block" >&2; exit 1; }

"$daemon" --host 127.0.0.1 --port 0 --data-dir "$work/var" > "$work/daemon.out" 2> "$work/daemon.log" &
pid=$!
for _ in $(seq 1 200); do
  port=$(sed -n 's/^brdfmapd listening on http:\/\/127\.0\.0\.1:\([0-9]*\)$/\1/p' "$work/daemon.out")
  [ -n "$port" ] && break
  sleep 0.05
done
[ -n "${port:-}" ] || { echo "brdfmapd did not start" >&2; cat "$work/daemon.log" >&2; exit 1; }

# Run it as written; only the server address and the build folder differ from the README.
mkdir -p "$work/build/server/cli"
ln -s "$cli" "$work/build/server/cli/brdfmap"
sed -e "s|^URL=http://127.0.0.1:8080$|URL=http://127.0.0.1:$port|" "$work/walkthrough.sh" > "$work/run.sh"
grep -q "127.0.0.1:$port" "$work/run.sh" || { echo "the walkthrough must start with URL=http://127.0.0.1:8080" >&2; exit 1; }
(cd "$work" && timeout 600 bash -euo pipefail run.sh) > "$work/output.txt"
cat "$work/output.txt"

# What the walkthrough promises: a finished fit, a reconstructed table and a PNG preview.
grep -q '^status: succeeded$' "$work/output.txt" || { echo "the fit did not succeed" >&2; exit 1; }
head -c 8 "$work/preview.png" | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a' ||
  { echo "preview.png is not a PNG" >&2; exit 1; }
grep -q '^theta_i,phi_i,theta_o,phi_o,r,g,b$' "$work/reconstructed.csv" ||
  { echo "reconstructed.csv has no table header" >&2; exit 1; }
echo "walkthrough OK"
