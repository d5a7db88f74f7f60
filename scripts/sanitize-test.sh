#!/usr/bin/env bash
# The sanitizer and fuzzing leg of `make test`:
#   1. builds the core layers, the doblab CLI and the unit tests with clang, ASan + UBSan
#      (-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all) in build-asan/
#      (no DDS node is built: the unit tests do not start participants);
#   2. runs the unit tests (they also run the instrumented CLI);
#   3. builds the libFuzzer targets of tests/fuzz and runs each from its committed seed corpus
#      for FUZZ_SECONDS (default 20) seconds.
# Any sanitizer report, test failure or fuzzer finding exits non-zero. Installs clang and
# libFuzzer with apt when they are missing. From scratch on 2 cores about 7 minutes (measured
# 2026-12-23, unity build: build 239 s, unit tests 127 s two suites at a time, fuzzers 64 s).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD_ASAN:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-20}
JOBS=${JOBS:-2}
FUZZERS=(fuzz_config fuzz_set fuzz_sample_check fuzz_run_dir fuzz_http)

T0=$(date +%s)
log() { echo "sanitize-test [$(( $(date +%s) - T0 )) s]: $*"; }
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

fuzzer_runtime_present() {
  compgen -G "/usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a" >/dev/null
}

# ---- tools ----
if ! command -v clang++ >/dev/null 2>&1; then
  log "installing clang"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang
fi
if ! fuzzer_runtime_present; then
  major=$(clang++ --version | sed -n 's/.*clang version \([0-9][0-9]*\)\..*/\1/p' | head -1)
  log "installing libfuzzer-${major}-dev"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "libfuzzer-${major}-dev"
fi

# ---- build ----
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
mkdir -p "$BUILD"
# -O1 -g1: what ASan recommends, and about half the compile time of -O2 -g
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS="-O1 -g1" -DCMAKE_CXX_COMPILER=clang++ \
      -DDOBLAB_SANITIZE=ON -DDOBLAB_FUZZ=ON "${launcher[@]}" >"$BUILD/configure.log" 2>&1 ||
  { cat "$BUILD/configure.log"; exit 1; }
log "building unit_tests, doblab and ${FUZZERS[*]} in $BUILD (ASan + UBSan)"
cmake --build "$BUILD" -j"$JOBS" --target unit_tests "${FUZZERS[@]}"

# halt on the first report of either sanitizer; symbolized stacks
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

# ---- unit tests ----
# One process per test suite, $JOBS at a time, the longest suites first (measured under ASan on
# 2026-12-23: AnalysisDesignConfig 89 s, AnalysisSweep 38 s, AnalysisDesign 35 s, ... of 307 s in
# all), so that both cores stay busy to the end: gtest's own shards split by test index and
# left one shard idle for two minutes. Every listed test must have passed (no suite lost).
log "unit tests under ASan + UBSan ($JOBS suites at a time)"
logs="$BUILD/unit-logs"
rm -rf "$logs" && mkdir -p "$logs"
listing=$("$BUILD/unit_tests" --gtest_list_tests)
mapfile -t suites < <(sed -n 's|^\([A-Za-z0-9_/]*\)\.$|\1|p' <<<"$listing")
listed=$(grep -c '^  ' <<<"$listing")
first=(AnalysisDesignConfig AnalysisSweep AnalysisDesign ExpectCheck AnalysisIntervals AnalysisCli DashboardPlot)
declare -A listed_suite=() is_first=()
for s in "${suites[@]}"; do listed_suite[$s]=1; done
order=()
for s in "${first[@]}"; do
  is_first[$s]=1
  [ -n "${listed_suite[$s]:-}" ] && order+=("$s")
done
for s in "${suites[@]}"; do [ -n "${is_first[$s]:-}" ] || order+=("$s"); done
run_suite() {
  local log="$logs/${1//\//_}.log" rc=0
  timeout 900 "$BUILD/unit_tests" --gtest_filter="$1.*" --gtest_brief=1 >"$log" 2>&1 || rc=$?
  echo "$rc" >"$log.rc"  # 124: the suite timed out
}
running=0
for s in "${order[@]}"; do
  if ((running >= JOBS)); then wait -n || true; running=$((running - 1)); fi
  run_suite "$s" &
  running=$((running + 1))
done
wait
unit_status=0
passed=0
for s in "${order[@]}"; do
  log_file="$logs/${s//\//_}.log"
  if [ "$(cat "$log_file.rc" 2>/dev/null)" != 0 ]; then
    unit_status=1
    log "suite $s FAILED, exit $(cat "$log_file.rc" 2>/dev/null) (log: $log_file):"
    tail -60 "$log_file"
  fi
  n=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) tests\{0,1\}\.$/\1/p' "$log_file" | tail -1)
  k=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) tests\{0,1\}[.,].*$/\1/p' "$log_file" | tail -1)
  passed=$((passed + ${n:-0} + ${k:-0}))
done
[ "$unit_status" -eq 0 ] || exit 1
if [ "$passed" -ne "$listed" ]; then
  log "unit tests: $passed passed or skipped of $listed listed"
  exit 1
fi
log "unit tests: all $passed tests of ${#order[@]} suites passed"

# ---- fuzzers ----
mkdir -p "$BUILD/fuzz"
status=0
for f in "${FUZZERS[@]}"; do
  target=${f#fuzz_}
  work="$BUILD/fuzz/$target"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
  dict=()
  if [ "$f" = fuzz_config ] || [ "$f" = fuzz_set ]; then dict=(-dict=tests/fuzz/yaml.dict); fi
  log "fuzzing $f for ${FUZZ_SECONDS}s"
  if timeout $((FUZZ_SECONDS + 120)) "$BUILD/$f" -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 \
       -max_len=8192 -print_final_stats=1 -artifact_prefix="$work/artifacts/" "${dict[@]}" \
       "$work/corpus" "tests/fuzz/corpus/$target" >"$work/log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
    log "$f: ${execs:-?} executions, no finding"
  else
    status=1
    log "$f: FINDING (log: $work/log, reproducer in $work/artifacts/)"
    tail -40 "$work/log"
  fi
done
exit $status
