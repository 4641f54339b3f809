#!/usr/bin/env bash
# Installs cpmsim from the build tree into a temporary prefix and uses it as a user would:
#  1. builds the examples as a separate project with find_package(cpmsim) and runs one;
#  2. builds and runs a consumer of find_package(cpmsim COMPONENTS core) with MuJoCo, NLopt,
#     toml++, fmt and nlohmann_json hidden from find_package, and checks that the whole package
#     does ask for them (so the check can fail);
#  3. copies the installed prefix elsewhere and writes a report with its cpmsim, with neither
#     --report-assets nor CPMSIM_REPORT_ASSETS: the page must inline the installed assets (marked
#     in the copy), also through a symlink to the tool, and with the build's default assets
#     folder hidden in a private mount namespace (unshare, as root; without one the test ends
#     as skipped, exit 77, after the other checks).
set -euo pipefail
build_dir="$1"
source_dir="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "package consumer: FAIL: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
test -f "$tmp/prefix/include/cpmsim/cpmsim.hpp" || fail "headers not installed"
test -x "$tmp/prefix/bin/cpmsim" || fail "bin/cpmsim not installed"
test -f "$tmp/prefix/share/doc/cpmsim/LICENSE" || fail "LICENSE not installed"

# 1. The examples: everything, cpmsim::cpmsim.
cmake -S "$source_dir/examples" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/build" >/dev/null
"$tmp/build/example_01_circle_tracking"

# 2. A user of the kinematics and the closed loop: cpmsim::core, which needs Eigen alone.
hide_studies=(-DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON -DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=ON
              -DCMAKE_DISABLE_FIND_PACKAGE_fmt=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)
hide_all=(-DCMAKE_DISABLE_FIND_PACKAGE_mujoco=ON "${hide_studies[@]}")
consumer() {  # consumer DIR "FIND_PACKAGE ARGUMENTS" TARGET: a project linking TARGET to main.cpp
  mkdir -p "$1"
  cat >"$1/CMakeLists.txt" <<EOF
cmake_minimum_required(VERSION 3.16)
project(cpmsim_consumer LANGUAGES CXX)
find_package(cpmsim 0.1 REQUIRED $2)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE $3)
EOF
  cat >"$1/main.cpp" <<'EOF'
// Kinematics, the MJCF export and a short closed-loop run, with the core headers only.
#include <cstdio>

#include <cpmsim/kinematics/kinematics.hpp>
#include <cpmsim/plant/mjcf.hpp>
#include <cpmsim/sim/simulation.hpp>

int main() {
  const cpmsim::Model model;
  const Eigen::Vector3d p1(0.6, 0.425, 0.3);
  cpmsim::KinematicsData kin;
  if (cpmsim::inverse_kinematics(model, p1, kin) != cpmsim::KinematicsStatus::ok) return 1;
  cpmsim::CircleTrajectory circle;
  circle.duration = 0.5;
  const cpmsim::SimulationResult r =
      cpmsim::simulate(model, circle, cpmsim::ControllerParams{}, cpmsim::SimulationOptions{});
  if (!r.status.ok() || !(r.metrics.position_rsme < 1e-3)) return 2;
  if (cpmsim::export_mjcf(model, p1, cpmsim::MjcfOptions{}).find("<mujoco") == std::string::npos) {
    return 3;
  }
  std::printf("core consumer: position RSME %.3e m over %.1f s\n", r.metrics.position_rsme,
              circle.duration);
  return 0;
}
EOF
}
configure() {  # configure DIR [cmake options]: configures DIR into DIR-build, log in DIR.log
  local dir="$1"
  shift
  cmake -S "$dir" -B "$dir-build" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
    "$@" >"$dir.log" 2>&1
}
consumer "$tmp/core" "COMPONENTS core" cpmsim::core
cat >>"$tmp/core/CMakeLists.txt" <<'EOF'
foreach(t cpmsim::cpmsim cpmsim::mujoco)
  if(TARGET ${t})
    message(FATAL_ERROR "find_package(cpmsim COMPONENTS core) defined ${t}")
  endif()
endforeach()
EOF
configure "$tmp/core" "${hide_all[@]}" ||
  { cat "$tmp/core.log" >&2; fail "COMPONENTS core needs a package it should not"; }
cmake --build "$tmp/core-build" >/dev/null
"$tmp/core-build/consumer"
# Nothing but the core library (and the C++ runtime) on its link line.
link_line="$(cat "$tmp/core-build/CMakeFiles/consumer.dir/link.txt")"
for lib in mujoco nlopt tomlplusplus fmt libcpmsim.a; do
  case "$link_line" in *"$lib"*) fail "the core consumer links $lib: $link_line" ;; esac
done
grep -q 'libcpmsim_core.a' <<<"$link_line" || fail "the core consumer does not link libcpmsim_core.a"
# The oracle can fail: the whole package does need NLopt and toml++ (and MuJoCo when built with it).
consumer "$tmp/all" "" cpmsim::cpmsim
if configure "$tmp/all" "${hide_all[@]}"; then
  fail "find_package(cpmsim) configured with its dependencies hidden: the check above proves nothing"
fi
# COMPONENTS mujoco, in a build with MuJoCo: the MuJoCo plant without the studies' packages.
if compgen -G "$tmp/prefix/lib*/cmake/cpmsim/cpmsimMujocoTargets.cmake" >/dev/null; then
  consumer "$tmp/mujoco" "COMPONENTS mujoco" cpmsim::mujoco
  configure "$tmp/mujoco" "${hide_studies[@]}" ||
    { cat "$tmp/mujoco.log" >&2; fail "COMPONENTS mujoco needs a package of the studies"; }
fi

# 3. The installed tool away from the source tree finds its own report assets.
cp -a "$tmp/prefix" "$tmp/moved"
assets="$tmp/moved/share/cpmsim/report-assets"
for f in three/build/three.min.js three/examples/js/controls/OrbitControls.js \
  uplot/dist/uPlot.iife.min.js uplot/dist/uPlot.min.css three/package.json uplot/package.json \
  three/LICENSE uplot/LICENSE; do
  test -f "$assets/$f" || fail "report asset $f not installed"
done
# The build's default folder (the source tree's web/node_modules) still exists here, so the
# installed copies are marked to tell which ones a report inlined.
printf '\n/* installed-three-marker */\n' >>"$assets/three/build/three.min.js"
printf '\n/* installed-uplot-marker */\n' >>"$assets/uplot/dist/uPlot.iife.min.js"
sed -i 's/^\(  "version": "[^"]*\)"/\1+installed"/' "$assets/three/package.json" \
  "$assets/uplot/package.json"
scenario="$source_dir/scenarios/paper_circle.toml"
report() {  # report OUT.html [tool]: a report with no --report-assets and no CPMSIM_REPORT_ASSETS
  env -u CPMSIM_REPORT_ASSETS "${2:-$tmp/moved/bin/cpmsim}" simulate "$scenario" --report "$1" \
    >/dev/null
}
uses_installed() {  # the libraries and their versions (the page's data) from the installed copy
  grep -q 'installed-three-marker' "$1" && grep -q 'installed-uplot-marker' "$1" &&
    grep -q '"libraries":{"three":"[^"]*+installed","uplot":"[^"]*+installed"}' "$1"
}
report "$tmp/installed.html"
uses_installed "$tmp/installed.html" || fail "the installed tool did not inline its installed assets"
mkdir "$tmp/on-path" && ln -s "$tmp/moved/bin/cpmsim" "$tmp/on-path/cpmsim"
report "$tmp/symlink.html" "$tmp/on-path/cpmsim"
uses_installed "$tmp/symlink.html" || fail "through a symlink, the tool did not find its assets"
# Precedence: $CPMSIM_REPORT_ASSETS and --report-assets come before the installed copy.
default_assets="$(sed -n 's/^CPMSIM_REPORT_ASSETS_DIR:PATH=//p' "$build_dir/CMakeCache.txt")"
CPMSIM_REPORT_ASSETS="$default_assets" "$tmp/moved/bin/cpmsim" simulate "$scenario" \
  --report "$tmp/env.html" >/dev/null
grep -q 'installed-three-marker' "$tmp/env.html" && fail "CPMSIM_REPORT_ASSETS was not used first"
rc=0
"$tmp/moved/bin/cpmsim" simulate "$scenario" --report "$tmp/opt.html" \
  --report-assets "$tmp/no-such-folder" >/dev/null 2>"$tmp/opt.err" || rc=$?
[ "$rc" = 2 ] && grep -q "$tmp/no-such-folder" "$tmp/opt.err" ||
  fail "--report-assets was not used first (exit $rc: $(cat "$tmp/opt.err"))"
# With the build's default folder hidden (a private mount namespace, where one can be made).
# Without one (unshare refused: not root, or a sandbox), the other checks still run and the test
# ends with exit 77, which ctest reports as skipped (SKIP_RETURN_CODE) instead of as passed.
[ -d "$default_assets" ] || fail "the build's default assets folder $default_assets is missing"
hidden_checked=0
if unshare --mount --propagation private true 2>/dev/null; then
  hidden_checked=1
  mkdir "$tmp/empty"
  unshare --mount --propagation private bash -c \
    'mount --bind "$1" "$2" && test ! -e "$2/three" && env -u CPMSIM_REPORT_ASSETS "$3" simulate "$4" --report "$5" >/dev/null' \
    _ "$tmp/empty" "$default_assets" "$tmp/moved/bin/cpmsim" "$scenario" "$tmp/hidden.html" ||
    fail "the installed tool failed with the source tree's assets hidden"
  uses_installed "$tmp/hidden.html" || fail "with the source tree's assets hidden, no installed assets"
  echo "package consumer: report written with the source tree's assets hidden"
fi
# Without its installed copy, the tool falls back to the build's default.
rm -rf "$assets"
report "$tmp/fallback.html"
grep -q 'installed-three-marker' "$tmp/fallback.html" && fail "fallback report has the removed assets"
echo "package consumer: find_package(cpmsim) and COMPONENTS core build and run; installed report assets found OK"
if [ "$hidden_checked" = 0 ]; then
  echo "package consumer: SKIPPED the hidden-assets check: no private mount namespace" \
       "(unshare --mount failed); every other check passed"
  exit 77
fi
