#!/usr/bin/env bash
# Builds cpmsim with its tests and runs all of them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# chromium for the report test (test/cli/report_browser_test.mjs); CPMSIM_WITH_MUJOCO=ON makes a
# missing MuJoCo fail the configure instead of silently skipping its cross-validation tests.
CPMSIM_WITH_BROWSER=1 bash "$root/scripts/build.sh" -DCPMSIM_BUILD_TESTS=ON -DCPMSIM_WITH_MUJOCO=ON
cd "$root/build"
ctest --output-on-failure -j "$(nproc)"
