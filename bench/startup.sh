#!/usr/bin/env bash
# The start-up and I/O section (issue 29) and the dj_brdf peer section, on their own: builds
# bench_startup (and bench_djbrdf when BRDFMAP_DJ_BRDF names a dj_brdf checkout: the directory
# of dj_brdf.h, e.g. a clone of https://github.com/jdupuy/dj_brdf, kept outside this
# repository), runs them, and puts both sections into bench/REPORT.md in place of the previous
# ones, their goal lines into its goal list (and the analysis as bench/ANALYSIS.md has it).
# Usage: bash bench/startup.sh [--quick]
#        bash bench/startup.sh --fragments-only DIR [--quick]
#          (bench/run.sh: run both, write DIR/startup.md and DIR/djbrdf.md, touch nothing else)
# Environment: BRDFMAP_BENCH_BUILD = build directory (default <repo>/build-bench),
# BRDFMAP_DJ_BRDF = the dj_brdf checkout (unset: the peer section says it was not measured).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BRDFMAP_BENCH_BUILD:-$ROOT/build-bench}
FRAGMENTS=""
QUICK=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --fragments-only) FRAGMENTS=${2:?--fragments-only needs a directory}; shift 2 ;;
    --quick) QUICK="--quick"; shift ;;
    *) echo "usage: bash bench/startup.sh [--fragments-only DIR] [--quick]" >&2; exit 2 ;;
  esac
done
SPLICE=0
if [[ -z "$FRAGMENTS" ]]; then
  SPLICE=1
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBRDFMAP_BUILD_TESTS=OFF \
    -DBRDFMAP_BUILD_SERVER=ON -DBRDFMAP_BUILD_BENCH=ON -DBRDFMAP_DJ_BRDF="${BRDFMAP_DJ_BRDF:-}" \
    >/dev/null
  targets=(bench_startup brdfmap brdfmapd)
  if [[ -n "${BRDFMAP_DJ_BRDF:-}" ]]; then targets+=(bench_djbrdf); fi
  cmake --build "$BUILD" -j2 --target "${targets[@]}"
  FRAGMENTS="$BUILD/bench-fragments"
fi
mkdir -p "$FRAGMENTS"
LOAD_BEFORE=$(cut -d' ' -f1-3 /proc/loadavg)

echo "== bench_startup" >&2
"$BUILD/bench/bench_startup" --cli "$BUILD/server/cli/brdfmap" \
  --daemon "$BUILD/server/daemon/brdfmapd" --fragments "$FRAGMENTS" $QUICK \
  > "$FRAGMENTS/bench_startup.out" 2> "$FRAGMENTS/bench_startup.log"
if [[ -n "${BRDFMAP_DJ_BRDF:-}" && -x "$BUILD/bench/bench_djbrdf" ]]; then
  echo "== bench_djbrdf (dj_brdf from $BRDFMAP_DJ_BRDF)" >&2
  "$BUILD/bench/bench_djbrdf" --fragments "$FRAGMENTS" $QUICK \
    > "$FRAGMENTS/bench_djbrdf.out" 2> "$FRAGMENTS/bench_djbrdf.log"
else
  echo "== bench_djbrdf skipped: BRDFMAP_DJ_BRDF does not name a built dj_brdf checkout" >&2
  printf '%s\n\n%s\n\n' "## dj_brdf as a peer" \
    "Not measured (issue 29): BRDFMAP_DJ_BRDF was not set to a dj_brdf checkout (the directory of dj_brdf.h), so bench_djbrdf was not built." \
    > "$FRAGMENTS/djbrdf.md"
fi
if [[ $SPLICE == 0 ]]; then exit 0; fi

# These sections come from another run than the rest of the report: each says which.
RUN_NOTE="Run on its own by \`bash bench/startup.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC') at commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown); load average (1, 5, 15 min) before: $LOAD_BEFORE."
python3 - "$ROOT/bench/REPORT.md" "$ROOT/bench/ANALYSIS.md" "$RUN_NOTE" "$FRAGMENTS/startup.md" \
  "$FRAGMENTS/djbrdf.md" <<'PY'
import re, sys
report_path, analysis_path, run_note, *fragment_paths = sys.argv[1:]
lines = open(report_path).read().split("\n")
# The written analysis as bench/ANALYSIS.md has it now (it discusses these sections too).
analysis = open(analysis_path).read().rstrip("\n").split("\n") + [""]
start = lines.index(analysis[0])
end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("## "))
lines[start:end] = analysis
goal = re.compile(r"\*\*(met|MISSED)\*\*|\*\*not measured\*\*|^Not measured")
new_goals = []
for path in fragment_paths:
    section = open(path).read().rstrip("\n").split("\n") + [""]
    section[1:1] = ["", run_note]
    heading = section[0]
    new_goals += ["- " + l.removeprefix("- ") for l in section if goal.search(l)]
    if heading in lines:
        start = lines.index(heading)
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
        lines[start:end] = section
    else:
        at = lines.index("## Method notes")
        lines[at:at] = section
# The goal list: this script's earlier lines out, the new ones at its end.
start = lines.index("## Goals") + 2
end = next(i for i in range(start, len(lines)) if not lines[i].startswith("- "))
kept = [l for l in lines[start:end]
        if "(issue 29)" not in l and "BRDFMAP_DJ_BRDF" not in l]
lines[start:end] = kept + new_goals
open(report_path, "w").write("\n".join(lines))
PY
echo "updated $ROOT/bench/REPORT.md (start-up and dj_brdf sections)" >&2
