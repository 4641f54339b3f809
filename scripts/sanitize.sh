#!/usr/bin/env bash
# The instrumented tree build-asan/: cpmsim, its CLI, its tests and its fuzzer, compiled by clang
# with AddressSanitizer (and LeakSanitizer), UndefinedBehaviorSanitizer and libFuzzer's coverage
# instrumentation, so that one build serves the tests here and scripts/fuzz.sh. Runs the tests
# that exercise C++ code (ctest -L sanitize: the label test/CMakeLists.txt gives them); any
# sanitizer report fails the test that triggered it.
# Usage: sanitize.sh [--all] [--no-tests] [--target NAME]... [-- CTEST_ARGUMENT...]
#   --all          every test, whatever its label (scripts/ci-full.sh), not only `sanitize`, and
#                  the two heavy unit programs a CI run leaves out (CPMSIM_SANITIZE_HEAVY_TESTS)
#   --no-tests     configure and build only (scripts/fuzz.sh)
#   --target NAME  build only NAME and what it needs (repeatable)
# ASAN_OPTIONS from the environment come last, so that they win (scripts/ci-full.sh adds
# detect_stack_use_after_return=1: fake stack frames for every call, too slow for every
# submission).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-asan"
labels=(-L sanitize)
heavy=OFF  # CPMSIM_SANITIZE_HEAVY_TESTS (test/unit/CMakeLists.txt): ON with --all
run_tests=1
targets=()
ctest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --all) labels=(); heavy=ON; shift ;;
    --no-tests) run_tests=0; shift ;;
    --target)
      [ $# -ge 2 ] || { echo "sanitize.sh: --target needs a name" >&2; exit 2; }
      targets+=(--target "$2"); shift 2 ;;
    --) shift; ctest_args=("$@"); break ;;
    *) echo "sanitize.sh: unknown argument '$1' (expected --all, --no-tests, --target NAME or -- CTEST_ARGS)" >&2
       exit 2 ;;
  esac
done
# clang and its sanitizer runtimes (libFuzzer's among them).
bash "$root/scripts/install-deps.sh" --fuzz
# Also for the test discovery that runs the test programs during the build.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# -O2 without NDEBUG: the asserts (Eigen's too) stay on. At -O1 clang leaves Eigen's coefficient
# accessors as calls and the tests ran 30-50 times slower than in Release; -O2 compiles as fast
# (and the libraries force Eigen's small functions inline: top CMakeLists.txt).
# -gline-tables-only: file and line (inlined frames too) in every stack trace, without the type
# information that costs compile and link time.
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
  -DCPMSIM_SANITIZE=ON -DCPMSIM_BUILD_FUZZERS=ON -DCPMSIM_BUILD_TESTS=ON \
  -DCPMSIM_SANITIZE_HEAVY_TESTS="$heavy" \
  -DCPMSIM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" ${targets[@]+"${targets[@]}"}
[ "$run_tests" = 1 ] || exit 0
cd "$build"
ctest --output-on-failure -j "$(nproc)" ${labels[@]+"${labels[@]}"} ${ctest_args[@]+"${ctest_args[@]}"}
