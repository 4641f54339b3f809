#!/usr/bin/env bash
# Everything the per-submission CI (.ci/run) leaves out, for a person to run before a release or
# after a change to the sanitizer or fuzzing set-up (a few hours on 2 cores):
#   - the Release build and every test (scripts/test.sh), as .ci/run;
#   - every test of the instrumented build, every label, under ASan + LSan + UBSan in build-asan/, with
#     detect_stack_use_after_return=1 (ASan's fake stack frames: a use of a returned frame's
#     local is found, at a cost in time that every submission need not pay);
#   - the fuzzer for FUZZ_SECONDS (default 1800) on every core (-fork).
# Usage: ci-full.sh [FUZZ_SECONDS]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fuzz_seconds="${1:-1800}"
bash "$root/scripts/test.sh"
ASAN_OPTIONS="detect_stack_use_after_return=1:${ASAN_OPTIONS:-}" bash "$root/scripts/sanitize.sh" --all
bash "$root/scripts/fuzz.sh" "$fuzz_seconds" -fork="$(nproc)"
