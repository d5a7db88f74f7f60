#!/usr/bin/env bash
# The sanitizer and fuzzing leg of `make test` (issue 14):
#   1. builds doblab_core, the doblab CLI and the unit tests with clang, ASan + UBSan
#      (-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all) in build-asan/
#      (no DDS node is built: the unit tests do not start participants);
#   2. runs the unit tests (they also run the instrumented CLI);
#   3. builds the libFuzzer targets of tests/fuzz and runs each from its committed seed corpus
#      for FUZZ_SECONDS (default 20) seconds.
# Any sanitizer report, test failure or fuzzer finding exits non-zero. Installs clang and
# libFuzzer with apt when they are missing. From scratch on 2 cores about 15 minutes (measured
# 2026-12-20: build 600 s, unit tests 231 s in two shards, fuzzers 64 s).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD_ASAN:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-20}
JOBS=${JOBS:-2}
FUZZERS=(fuzz_config fuzz_set fuzz_sample_check)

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
# In $JOBS gtest shards at once (the tests' files and directories are per process): one core
# each instead of one core in all.
log "unit tests under ASan + UBSan ($JOBS shards)"
shard_pids=()
for ((i = 0; i < JOBS; i++)); do
  GTEST_TOTAL_SHARDS=$JOBS GTEST_SHARD_INDEX=$i timeout 900 "$BUILD/unit_tests" --gtest_brief=1 \
    >"$BUILD/unit-shard-$i.log" 2>&1 &
  shard_pids+=($!)
done
unit_status=0
for ((i = 0; i < JOBS; i++)); do
  if wait "${shard_pids[$i]}"; then
    log "shard $i: $(grep -E '^\[  PASSED  \]' "$BUILD/unit-shard-$i.log" | tail -1)"
  else
    unit_status=1
    log "shard $i FAILED (log: $BUILD/unit-shard-$i.log):"
    tail -60 "$BUILD/unit-shard-$i.log"
  fi
done
[ "$unit_status" -eq 0 ] || exit 1

# ---- fuzzers ----
mkdir -p "$BUILD/fuzz"
status=0
for f in "${FUZZERS[@]}"; do
  target=${f#fuzz_}
  work="$BUILD/fuzz/$target"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
  dict=()
  if [ "$f" != fuzz_sample_check ]; then dict=(-dict=tests/fuzz/yaml.dict); fi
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
