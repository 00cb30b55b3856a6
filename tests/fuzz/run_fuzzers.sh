#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for a fixed time each.
#   tests/fuzz/run_fuzzers.sh [BUILD_DIR] [SECONDS_PER_TARGET] [TARGET...]
# Defaults: build-fuzz, 60 s, all targets. The seed corpora in tests/data/fuzz/<target>/ are
# copied to BUILD_DIR/fuzz-corpus/<target>/ first (new inputs go there, never into the repo);
# crash, leak and timeout reproducers land in BUILD_DIR/fuzz-artifacts/<target>/.
# Exit status 1 when any target found a crash, 0 otherwise; prints executions per target.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build-fuzz}"
seconds="${2:-60}"
shift $(( $# > 2 ? 2 : $# )) || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(csv json astm utia merl rgl detect fit_request)
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
failed=0
total=0
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/fuzz_$t"
  if [ ! -x "$exe" ]; then
    echo "fuzz_$t: not built ($exe)"; failed=1; continue
  fi
  corpus="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$root/tests/data/fuzz/$t/"* "$corpus/" 2>/dev/null || true
  max_len=65536
  [ "$t" = merl ] && max_len=8192
  log="$build/fuzz-artifacts/$t.log"
  set +e
  "$exe" "$corpus" -max_total_time="$seconds" -max_len="$max_len" -timeout=30 \
    -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$artifacts" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  total=$((total + ${execs:-0}))
  if [ $rc -ne 0 ]; then
    failed=1
    echo "fuzz_$t: FAILED (exit $rc) after ${execs:-?} executions; see $log and $artifacts"
    grep -m5 -E 'ERROR|runtime error|uncaught|deadly' "$log" || true
  else
    echo "fuzz_$t: ok, ${execs} executions in ${seconds} s, corpus $(ls "$corpus" | wc -l) inputs"
  fi
done
echo "fuzz total: $total executions"
exit $failed
