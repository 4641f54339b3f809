#!/usr/bin/env bash
# Builds cpmsim with its tests and runs all of them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# chromium for the report test (test/cli/report_browser_test.mjs), pytest and matplotlib for the
# Python tests and examples; CPMSIM_WITH_MUJOCO=ON and CPMSIM_WITH_PYTHON=ON make a missing MuJoCo
# or pybind11 fail the configure instead of silently skipping their tests.
CPMSIM_WITH_BROWSER=1 CPMSIM_WITH_PYTHON_TESTS=1 bash "$root/scripts/build.sh" \
  -DCPMSIM_BUILD_TESTS=ON -DCPMSIM_WITH_MUJOCO=ON -DCPMSIM_WITH_PYTHON=ON
cd "$root/build"
ctest --output-on-failure -j "$(nproc)"
