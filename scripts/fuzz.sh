#!/usr/bin/env bash
# Fuzzes the scenario parser and its validation (fuzz/scenario_fuzzer.cpp) with libFuzzer for
# SECONDS (default 60), built with clang -fsanitize=fuzzer,address,undefined in build-fuzz/.
# Seeds: fuzz/corpus/ (the bad-input table of test/io/scenario_test.cpp and more) and scenarios/;
# new inputs go to build-fuzz/corpus/, findings to build-fuzz/artifacts/ (crash-*, timeout-*,
# oom-*, leak-*). Exits non-zero on a finding. Extra arguments go to libFuzzer, e.g. a longer run
# on two cores: bash scripts/fuzz.sh 3600 -fork=2
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="$root/build-fuzz"

bash "$root/scripts/install-deps.sh" --fuzz
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DCPMSIM_BUILD_FUZZERS=ON -DCPMSIM_BUILD_TESTS=OFF \
  -DCPMSIM_BUILD_CLI=OFF -DCPMSIM_BUILD_EXAMPLES=OFF -DCPMSIM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target scenario_fuzzer

mkdir -p "$build/corpus" "$build/artifacts"
log="$build/fuzz.log"
stamp="$build/fuzz.start"
touch "$stamp"
export ASAN_OPTIONS="detect_leaks=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# -timeout (whole seconds) only catches hangs; the harness itself fails any input slower than its
# budget (100 ms in a Release build, see fuzz/scenario_fuzzer.cpp).
status=0
"$build/fuzz/scenario_fuzzer" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 \
  -max_len=4096 -dict="$root/fuzz/scenario.dict" -artifact_prefix="$build/artifacts/" \
  -print_final_stats=1 "$@" "$build/corpus" "$root/fuzz/corpus" "$root/scenarios" \
  >"$log" 2>&1 || status=$?

grep -E '^scenario_fuzzer:|^stat::|^Done ' "$log" || true
findings=$(find "$build/artifacts" -type f -newer "$stamp" | wc -l)
echo "fuzz: ${seconds} s, corpus $(find "$build/corpus" -type f | wc -l) files in build-fuzz/corpus" \
     "(+ $(find "$root/fuzz/corpus" "$root/scenarios" -type f | wc -l) seeds), $findings new" \
     "finding(s) in build-fuzz/artifacts; log: $log"
if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
  grep -E 'scenario_fuzzer finding|ERROR|SUMMARY|runtime error' "$log" | head -20 >&2 || true
  echo "fuzz: FAILED (libFuzzer exit $status)" >&2
  exit 1
fi
echo "fuzz: no finding"
