#!/usr/bin/env bash
# The service sections on their own: builds bench_service and brdfmapd, runs the embedded-store
# section ("Service load (loopback)"), the two-replica PostgreSQL one ("Service load on two
# PostgreSQL replicas") or both, and puts them into bench/REPORT.md in place of the previous
# ones: each section with a line saying which run it comes from, its goal lines in the goal list
# in place of the old section's, and the analysis as bench/ANALYSIS.md has it now.
# Usage: bash bench/service.sh [--embedded | --postgres] [--quick]
#        bash bench/service.sh --splice-only DIR
#          (no build, no run: splice DIR/service.md and/or DIR/service_postgres.md, e.g. the
#          fragments of the last of several runs made by hand with build/bench/bench_service)
# Environment: BRDFMAP_BENCH_BUILD = build directory (default <repo>/build-bench).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BRDFMAP_BENCH_BUILD:-$ROOT/build-bench}
WHICH=(service service_postgres)
QUICK=""
SPLICE_FROM=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --embedded) WHICH=(service); shift ;;
    --postgres) WHICH=(service_postgres); shift ;;
    --quick) QUICK="--quick"; shift ;;
    --splice-only) SPLICE_FROM=${2:?--splice-only needs a directory}; shift 2 ;;
    *) echo "usage: bash bench/service.sh [--embedded | --postgres] [--quick] | --splice-only DIR" >&2; exit 2 ;;
  esac
done
if [[ -n "$SPLICE_FROM" ]]; then
  FRAGMENTS=$SPLICE_FROM
  WHICH=()
  for part in service service_postgres; do
    if [[ -f "$FRAGMENTS/$part.md" ]]; then WHICH+=("$part"); fi
  done
  if [[ ${#WHICH[@]} == 0 ]]; then echo "no service.md or service_postgres.md in $FRAGMENTS" >&2; exit 2; fi
  RUN_NOTE="From a run of bench_service made by hand (the analysis says which), spliced by \`bash bench/service.sh --splice-only\` on $(date -u '+%Y-%m-%d %H:%M UTC') at commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)."
else
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBRDFMAP_BUILD_TESTS=OFF \
    -DBRDFMAP_BUILD_SERVER=ON -DBRDFMAP_BUILD_BENCH=ON >/dev/null
  cmake --build "$BUILD" -j2 --target bench_service brdfmapd
  FRAGMENTS="$BUILD/bench-fragments"
  mkdir -p "$FRAGMENTS"
  LOAD_BEFORE=$(cut -d' ' -f1-3 /proc/loadavg)
  for part in "${WHICH[@]}"; do
    echo "== bench_service ($part)" >&2
    extra=()
    if [[ $part == service_postgres ]]; then extra=(--postgres); fi
    "$BUILD/bench/bench_service" --daemon "$BUILD/server/daemon/brdfmapd" --fragments "$FRAGMENTS" \
      $QUICK "${extra[@]}" > "$FRAGMENTS/bench_$part.out" 2> "$FRAGMENTS/bench_$part.log"
  done
  RUN_NOTE="Run on its own by \`bash bench/service.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC') at commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown); load average (1, 5, 15 min) before: $LOAD_BEFORE, after: $(cut -d' ' -f1-3 /proc/loadavg)."
fi
paths=()
for part in "${WHICH[@]}"; do paths+=("$FRAGMENTS/$part.md"); done
python3 - "$ROOT/bench/REPORT.md" "$ROOT/bench/ANALYSIS.md" "$RUN_NOTE" "${paths[@]}" <<'PY'
import re, sys
report_path, analysis_path, run_note, *fragment_paths = sys.argv[1:]
lines = open(report_path).read().split("\n")
goal = re.compile(r"\*\*(met|MISSED)\*\*|\*\*not measured\*\*|^Not measured")
analysis = open(analysis_path).read().rstrip("\n").split("\n") + [""]
start = lines.index(analysis[0])
end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("## "))
lines[start:end] = analysis
goals_start = lines.index("## Goals") + 2
goals_end = next(i for i in range(goals_start, len(lines)) if not lines[i].startswith("- "))
goal_list = lines[goals_start:goals_end]
for path in fragment_paths:
    section = open(path).read().rstrip("\n").split("\n") + [""]
    section[1:1] = ["", run_note]
    heading = section[0]
    new_goals = ["- " + l.removeprefix("- ") for l in section if goal.search(l)]
    start = lines.index(heading)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    old_goals = ["- " + l.removeprefix("- ") for l in lines[start:end] if goal.search(l)]
    # The old section's goal lines stand together in the list (both service sections have a
    # line of the same words, so they are found as a block, not one by one): replaced there.
    n = len(old_goals)
    at = next((i for i in range(len(goal_list) - n + 1) if n and goal_list[i:i + n] == old_goals), None)
    if at is None:
        goal_list = goal_list + new_goals
    else:
        goal_list[at:at + n] = new_goals
    lines[start:end] = section
goals_start = lines.index("## Goals") + 2
goals_end = next(i for i in range(goals_start, len(lines)) if not lines[i].startswith("- "))
lines[goals_start:goals_end] = goal_list
open(report_path, "w").write("\n".join(lines))
PY
echo "updated $ROOT/bench/REPORT.md (${WHICH[*]})" >&2
