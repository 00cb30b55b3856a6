#!/usr/bin/env bash
# Runs every benchmark of bench/ and writes bench/REPORT.md, bench/plots/*.png and
# bench/results/*.csv. Usage: bash bench/run.sh [--quick | --assemble-only]
#   --quick          one repeat per timing, 2 suite cases, short sweeps: a smoke run (a few
#                    minutes), not a report to commit.
#   --assemble-only  rebuild REPORT.md from the sections of the last run (build dir) without
#                    running anything (e.g. after editing bench/ANALYSIS.md).
# Environment: BRDFMAP_BENCH_BUILD = build directory (default <repo>/build-bench).
# Exit code: 0 when every program ran (goals missed are reported, not failures), else the
# failing program's exit code.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BRDFMAP_BENCH_BUILD:-$ROOT/build-bench}
QUICK=""
ASSEMBLE_ONLY=0
if [[ "${1:-}" == "--quick" ]]; then QUICK="--quick"
elif [[ "${1:-}" == "--assemble-only" ]]; then ASSEMBLE_ONLY=1
elif [[ -n "${1:-}" ]]; then
  echo "usage: bash bench/run.sh [--quick | --assemble-only]" >&2; exit 2
fi
START=$(date +%s)
FRAGMENTS="$BUILD/bench-fragments"
PLOTS="$ROOT/bench/plots"
RESULTS="$ROOT/bench/results"

if [[ $ASSEMBLE_ONLY == 0 ]]; then
LOAD_BEFORE=$(cut -d' ' -f1-3 /proc/loadavg)

cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBRDFMAP_BUILD_TESTS=OFF \
  -DBRDFMAP_BUILD_SERVER=ON -DBRDFMAP_BUILD_BENCH=ON -DBRDFMAP_DJ_BRDF="${BRDFMAP_DJ_BRDF:-}" >/dev/null
cmake --build "$BUILD" -j2 --target bench_accuracy bench_heldout bench_tradeoff bench_scaling \
  bench_render bench_preview bench_export bench_service brdfmapd bench_real bench_startup brdfmap
# dj_brdf as a peer: only when BRDFMAP_DJ_BRDF names a checkout (bench/startup.sh says so).
if [[ -n "${BRDFMAP_DJ_BRDF:-}" ]]; then cmake --build "$BUILD" -j2 --target bench_djbrdf; fi
BUILD_SECONDS=$(( $(date +%s) - START ))

rm -rf "$FRAGMENTS"
mkdir -p "$FRAGMENTS" "$PLOTS" "$RESULTS"
declare -A SECONDS_OF=()
# RUN_LABEL names a second run of the same program (its log, output and time).
run() {
  local program=$1; shift
  local name=${RUN_LABEL:-$program}
  local t0; t0=$(date +%s)
  echo "== $name" >&2
  "$BUILD/bench/$program" --fragments "$FRAGMENTS" --plots "$PLOTS" $QUICK "$@" \
    > "$FRAGMENTS/$name.out" 2> "$FRAGMENTS/$name.log"
  SECONDS_OF[$name]=$(( $(date +%s) - t0 ))
  echo "   ${SECONDS_OF[$name]} s" >&2
}
run bench_accuracy
run bench_heldout
run bench_tradeoff
run bench_scaling
run bench_render
run bench_preview
run bench_export
# Real measured files from $BRDFMAP_REAL_DATA (bench/real/README.md); says where to get them and
# writes a "not measured" section when they are absent. The RGL files have a section of their
# own: bash bench/real/run_real.sh --rgl.
run bench_real --instruments mini-diff,cornell
run bench_service --daemon "$BUILD/server/daemon/brdfmapd"
# The same mix on two replicas sharing one PostgreSQL cluster the program starts (issue 28).
RUN_LABEL=bench_service_postgres run bench_service --daemon "$BUILD/server/daemon/brdfmapd" --postgres
BRDFMAP_BENCH_BUILD="$BUILD" bash "$ROOT/bench/startup.sh" --fragments-only "$FRAGMENTS" $QUICK
# Last: a build from scratch of its own, with nothing else running (not in a quick run).
if [[ -z "$QUICK" ]]; then
  SETUP_T0=$(date +%s)
  bash "$ROOT/bench/setup_time.sh" "$FRAGMENTS"
  SECONDS_OF[setup]=$(( $(date +%s) - SETUP_T0 ))
fi
TOTAL=$(( $(date +%s) - START ))
{
  echo "QUICK='$QUICK'"; echo "TOTAL=$TOTAL"; echo "BUILD_SECONDS=$BUILD_SECONDS"
  echo "LOAD_BEFORE='$LOAD_BEFORE'"; echo "LOAD_AFTER='$(cut -d' ' -f1-3 /proc/loadavg)'"
  echo "RUN_DATE='$(date -u '+%Y-%m-%d %H:%M UTC')'"
  echo "COMMIT='$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)'"
  for k in "${!SECONDS_OF[@]}"; do echo "SECONDS_$k=${SECONDS_OF[$k]}"; done
} > "$FRAGMENTS/run.env"
fi
# The raw numbers next to the report, from the same fragments (also after --assemble-only, when a
# section was re-run on its own).
cp "$FRAGMENTS/accuracy.csv" "$FRAGMENTS/heldout.csv" "$FRAGMENTS/tradeoff.csv" "$RESULTS/"
for csv in "$FRAGMENTS"/real_*.csv; do if [[ -e $csv ]]; then cp "$csv" "$RESULTS/"; fi; done
# shellcheck disable=SC1091
source "$FRAGMENTS/run.env"

# A run from before bench_heldout existed has no held-out section: assemble without it.
HELDOUT_MD=()
HELDOUT_TIME="not run"
if [[ -f "$FRAGMENTS/heldout.md" ]]; then
  HELDOUT_MD=("$FRAGMENTS/heldout.md")
  HELDOUT_TIME="${SECONDS_bench_heldout:-?} s"
fi

# Likewise a run from before bench_preview existed has no preview section.
PREVIEW_MD=()
if [[ -f "$FRAGMENTS/preview.md" ]]; then PREVIEW_MD=("$FRAGMENTS/preview.md"); fi
# And one from before the set-up timing existed has no set-up section.
SETUP_MD=()
if [[ -f "$FRAGMENTS/setup.md" ]]; then SETUP_MD=("$FRAGMENTS/setup.md"); fi
# And one from before bench_export existed has no export section.
HAVE_EXPORT=0
if [[ -f "$FRAGMENTS/export.md" ]]; then HAVE_EXPORT=1; fi
# And one from before bench_real existed has no real-data section.
REAL_MD=()
if [[ -f "$FRAGMENTS/real.md" ]]; then REAL_MD=("$FRAGMENTS/real.md"); fi

COMPILER=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$BUILD/CMakeCache.txt")
{
  echo "# brdfmap benchmark report"
  echo
  echo "Generated by \`bash bench/run.sh${QUICK:+ $QUICK}\` on $RUN_DATE at commit $COMMIT."
  echo
  echo "Machine: nproc $(nproc), CPU \"$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n1)\"," \
       "$("${COMPILER:-c++}" --version | head -n1), Release build (-O3 via CMake's Release type)."
  echo "Load average (1, 5, 15 min) before the run: $LOAD_BEFORE; after: $LOAD_AFTER. Other"
  echo "processes shared the machine; all comparisons are ratios measured in the same run."
  echo
  echo "Runtime: ${TOTAL} s in total (build ${BUILD_SECONDS} s; accuracy ${SECONDS_bench_accuracy} s," \
       "held-out ${HELDOUT_TIME}," \
       "trade-off ${SECONDS_bench_tradeoff} s, scaling ${SECONDS_bench_scaling} s," \
       "renders ${SECONDS_bench_render} s, previews ${SECONDS_bench_preview:-?} s, exports ${SECONDS_bench_export:-?} s," \
       "service ${SECONDS_bench_service} s, service on PostgreSQL ${SECONDS_bench_service_postgres:-?} s, real data ${SECONDS_bench_real:-?} s, set-up ${SECONDS_setup:-?} s)."
  echo
  echo "## Goals"
  echo
  grep -h -E '\*\*(met|MISSED)\*\*|\*\*not measured\*\*|^Not measured' \
    "$FRAGMENTS/accuracy.md" ${HELDOUT_MD[@]+"${HELDOUT_MD[@]}"} "$FRAGMENTS/scaling.md" \
    "$FRAGMENTS/render.md" ${PREVIEW_MD[@]+"${PREVIEW_MD[@]}"} "$FRAGMENTS/service.md" \
    ${SETUP_MD[@]+"${SETUP_MD[@]}"} ${REAL_MD[@]+"${REAL_MD[@]}"} \
    $(ls "$FRAGMENTS"/export.md "$FRAGMENTS"/service_postgres.md "$FRAGMENTS"/startup.md "$FRAGMENTS"/djbrdf.md 2>/dev/null) | sed -e 's/^- //' -e 's/^/- /'
  echo
  if [[ -f "$ROOT/bench/ANALYSIS.md" ]]; then cat "$ROOT/bench/ANALYSIS.md"; echo; fi
  for part in accuracy heldout tradeoff scaling render preview export service service_postgres setup real startup djbrdf; do
    if [[ ($part == service_postgres || $part == startup || $part == djbrdf) && ! -f "$FRAGMENTS/$part.md" ]]; then continue; fi
    if [[ $part == heldout && ${#HELDOUT_MD[@]} == 0 ]]; then continue; fi
    if [[ $part == preview && ${#PREVIEW_MD[@]} == 0 ]]; then continue; fi
    if [[ $part == export && $HAVE_EXPORT == 0 ]]; then continue; fi
    if [[ $part == setup && ${#SETUP_MD[@]} == 0 ]]; then continue; fi
    if [[ $part == real && ${#REAL_MD[@]} == 0 ]]; then continue; fi
    cat "$FRAGMENTS/$part.md"
  done
  echo "## Method notes"
  echo
  cat "$ROOT/bench/METHODS.md"
} > "$ROOT/bench/REPORT.md"
echo "wrote $ROOT/bench/REPORT.md (${TOTAL} s)" >&2
