#!/usr/bin/env bash
# Builds cpmsim, its CLI and its tests with AddressSanitizer (with LeakSanitizer) and
# UndefinedBehaviorSanitizer in build-asan/ and runs the whole test suite there (ctest). Any
# sanitizer report fails the test that triggered it. The compiler is the default c++ (gcc).
# Extra arguments go to cmake.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-asan"
bash "$root/scripts/install-deps.sh"
# Also for the test discovery that runs the test programs during the build.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# -O1 -g without NDEBUG: readable stack traces, and the asserts stay on.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCPMSIM_SANITIZE=ON -DCPMSIM_BUILD_TESTS=ON -DCPMSIM_BUILD_BENCHMARKS=OFF "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)"
