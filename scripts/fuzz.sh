#!/usr/bin/env bash
# Fuzzes the scenario parser and its validation (fuzz/scenario_fuzzer.cpp) with libFuzzer for
# SECONDS (default 60), built with clang -fsanitize=fuzzer,address,undefined in the instrumented
# tree of the tests, build-asan/ (scripts/sanitize.sh; after it, the fuzzer is built already).
# Seeds: fuzz/corpus/ (the bad-input table of test/io/scenario_test.cpp and more) and scenarios/;
# new inputs go to build-asan/fuzz-corpus/, findings to build-asan/fuzz-artifacts/ (crash-*,
# timeout-*, oom-*, leak-*). Exits non-zero on a finding. Extra arguments go to libFuzzer, e.g. a longer run
# on two cores: bash scripts/fuzz.sh 3600 -fork=2
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="$root/build-asan"

bash "$root/scripts/sanitize.sh" --no-tests --target scenario_fuzzer

corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
mkdir -p "$corpus" "$artifacts"
log="$build/fuzz.log"
stamp="$build/fuzz.start"
touch "$stamp"
export ASAN_OPTIONS="detect_leaks=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# -timeout (whole seconds) only catches hangs; the harness itself fails any input slower than its
# budget (100 ms in a Release build, see fuzz/scenario_fuzzer.cpp).
status=0
"$build/fuzz/scenario_fuzzer" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 \
  -max_len=4096 -dict="$root/fuzz/scenario.dict" -artifact_prefix="$artifacts/" \
  -print_final_stats=1 "$@" "$corpus" "$root/fuzz/corpus" "$root/scenarios" \
  >"$log" 2>&1 || status=$?

grep -E '^scenario_fuzzer:|^stat::|^Done ' "$log" || true
findings=$(find "$artifacts" -type f -newer "$stamp" | wc -l)
echo "fuzz: ${seconds} s, corpus $(find "$corpus" -type f | wc -l) files in build-asan/fuzz-corpus" \
     "(+ $(find "$root/fuzz/corpus" "$root/scenarios" -type f | wc -l) seeds), $findings new" \
     "finding(s) in build-asan/fuzz-artifacts; log: $log"
if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
  grep -E 'scenario_fuzzer finding|ERROR|SUMMARY|runtime error' "$log" | head -20 >&2 || true
  echo "fuzz: FAILED (libFuzzer exit $status)" >&2
  exit 1
fi
echo "fuzz: no finding"
