#!/usr/bin/env bash
# Runs the real-data section on its own and puts it into the committed report: builds
# bench_real, runs it on every development file (or with the arguments given, e.g. --preset
# default,bounded), copies bench/results/real_*.csv and replaces the section "Real measurements
# (bench/real)" of bench/REPORT.md and its goal lines (inserted before "## Method notes" the
# first time). `bash bench/run.sh` produces the same section as part of the whole report.
#   --splice-only  put the last run's section (build dir) and the current ANALYSIS.md and
#                  METHODS.md into the report without building or running anything.
#   --rgl          the RGL files instead (bench_real --instruments rgl): section "Real
#                  measurements: RGL tensor files (bench/real)", goal lines "Goal (issue 27), RGL
#                  data", bench/results/real_rgl_*.csv; the goniometer section is left as it is.
#                  Without it the goniometer files run (--instruments mini-diff,cornell).
# Environment: BRDFMAP_REAL_DATA (required: the folder of the files, bench/real/README.md),
# BRDFMAP_BENCH_BUILD = build directory (default <repo>/build-bench).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BRDFMAP_BENCH_BUILD:-$ROOT/build-bench}
FRAGMENTS="$BUILD/bench-fragments"
REPORT="$ROOT/bench/REPORT.md"
SPLICE_ONLY=0
RGL=0
while [[ "${1:-}" == "--splice-only" || "${1:-}" == "--rgl" ]]; do
  if [[ "$1" == "--splice-only" ]]; then SPLICE_ONLY=1; else RGL=1; fi
  shift
done
if [[ $RGL == 1 ]]; then
  FRAGMENTS="$BUILD/bench-fragments-rgl"
  INSTRUMENTS=(--instruments rgl)
  CSV_GLOB=real_rgl_
  SECTION_HEAD='## Real measurements: RGL tensor files (bench/real)'
  GOAL_PREFIX='- Goal (issue 27), RGL data'
else
  INSTRUMENTS=(--instruments mini-diff,cornell)
  CSV_GLOB=real_
  SECTION_HEAD='## Real measurements (bench/real)'
  GOAL_PREFIX='- Goal (issue 26), real data'
fi
if [[ $SPLICE_ONLY == 0 ]]; then
if [[ -z "${BRDFMAP_REAL_DATA:-}" ]]; then
  echo "BRDFMAP_REAL_DATA is not set: see bench/real/README.md for where to get the files" >&2
  exit 2
fi
# An existing build directory keeps its configuration (e.g. the development build with tests).
if [[ ! -f "$BUILD/CMakeCache.txt" ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBRDFMAP_BUILD_TESTS=OFF >/dev/null
fi
cmake --build "$BUILD" -j2 --target bench_real
mkdir -p "$FRAGMENTS"
rm -f "$FRAGMENTS"/real_*.csv "$FRAGMENTS/real.md"
T0=$(date +%s)
LOAD_BEFORE=$(cut -d' ' -f1-3 /proc/loadavg)
"$BUILD/bench/bench_real" --fragments "$FRAGMENTS" "${INSTRUMENTS[@]}" "$@" > "$FRAGMENTS/bench_real.out" 2> "$FRAGMENTS/bench_real.log"
echo "bench_real: $(( $(date +%s) - T0 )) s" >&2
cp "$FRAGMENTS"/${CSV_GLOB}*.csv "$ROOT/bench/results/"
{
  echo "Run on its own by \`bash bench/real/run_real.sh $(echo $([[ $RGL == 1 ]] && echo --rgl) "$@")\` on $(date -u '+%Y-%m-%d %H:%M UTC') at commit" \
       "$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown); load average (1, 5, 15 min)" \
       "before the run $LOAD_BEFORE, after it $(cut -d' ' -f1-3 /proc/loadavg) (other processes shared the machine)."
  echo
} > "$FRAGMENTS/real.stamp"
fi
# The section runs from its heading to the next level-2 heading; goal lines are recognised by
# their "Goal (issue 26), real data" (or "Goal (issue 27), RGL data") prefix.
# The analysis (bench/ANALYSIS.md, hand-written) and the method notes (bench/METHODS.md) replace
# their copies in the report.
awk -v section="$FRAGMENTS/real.md" -v stamp="$FRAGMENTS/real.stamp" -v analysis="$ROOT/bench/ANALYSIS.md" \
    -v methods="$ROOT/bench/METHODS.md" -v analysis_head="$(head -n1 "$ROOT/bench/ANALYSIS.md")" \
    -v section_head="$SECTION_HEAD" -v goal_prefix="$GOAL_PREFIX" '
  function emit_section(  line, n) {
    n = 0
    while ((getline line < section) > 0) {
      print line
      if (++n == 2) { while ((getline line < stamp) > 0) print line }
    }
    close(section); close(stamp)
  }
  function emit_goals(  line) {
    while ((getline line < section) > 0) if (index(line, goal_prefix) == 1) print line
    close(section)
  }
  function emit_analysis(  line) {
    while ((getline line < analysis) > 0) print line
    print ""
    close(analysis)
  }
  $0 == analysis_head { emit_analysis(); skipping = 1; next }
  index($0, goal_prefix) == 1 { next }
  /^## Goals/ { print; in_goals = 1; next }
  in_goals && /^$/ && seen_goal { emit_goals(); in_goals = 0 }
  in_goals && /^- / { seen_goal = 1 }
  index($0, section_head) == 1 { emit_section(); skipping = 1; done = 1; next }
  skipping && /^## / { skipping = 0 }
  skipping { next }
  /^## Method notes/ {
    if (!done) emit_section()
    print; print ""
    while ((getline line < methods) > 0) print line
    exit
  }
  { print }
' "$REPORT" > "$REPORT.new"
mv "$REPORT.new" "$REPORT"
echo "updated $REPORT and bench/results/real_*.csv" >&2
