#!/usr/bin/env bash
# Installs the Debian packages cpmsim needs that are missing (run as root on Debian 12).
# Usage: install-deps.sh [--fuzz]
set -euo pipefail

packages=(
  g++ make cmake
  libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libnlopt-dev libbenchmark-dev
  # xsimd, headers only: the lane engine's AVX2 and AVX-512 kernels (sim/lanes.hpp).
  libxsimd-dev
  # SLEEF: the Stribeck friction's tanh and exp, the same bits in the scalar loop and the lanes.
  libsleef-dev
  # pagmo's NSGA-II for cpmsim design (with its Boost and TBB).
  libpagmo-dev
  # MuJoCo 2.2.2 (validate, --plant mujoco); its CMake config also needs qhull's headers and
  # OpenGL's (find_dependency(OpenGL)).
  libmujoco-dev libqhull-dev libgl-dev
  # The Python package cpmsim (python/): pybind11 against Debian's Python 3 and numpy.
  pybind11-dev python3-dev python3-numpy
  # Debian's Python 3 (/usr/bin/python3), with which the CLI tests read JSON and CSV and the
  # README's table scripts compute their figures (test/cli/lib.sh, scripts/lib.sh).
  python3
  # MPI for sweep and montecarlo over ranks (mpirun -np N cpmsim sweep ...; docs/cluster.md).
  openmpi-bin libopenmpi-dev
  # util-linux's script (a pty for the progress bar's test, test/cli/progress_cli_test.sh) and
  # unshare (a private mount namespace for the package test's hidden-assets check).
  bsdutils util-linux
)
# --fuzz (scripts/fuzz.sh): clang and its runtimes for libFuzzer, ASan and UBSan as well.
if [ "${1:-}" = "--fuzz" ]; then packages+=(clang libclang-rt-14-dev); fi
# The HTML report's npm libraries (scripts/web-deps.sh): node and npm from Debian unless on PATH;
# CPMSIM_WITH_BROWSER=1 (scripts/test.sh) adds chromium, in which the report test opens it.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)
if [ "${CPMSIM_WITH_BROWSER:-0}" = 1 ]; then packages+=(chromium); fi
# CPMSIM_WITH_PYTHON_TESTS=1 (scripts/test.sh): pytest and matplotlib for test/python and
# examples/python; venv, setuptools, wheel and build for pip install and the wheel
# (pyproject.toml, test/python/package_test.sh); mypy for the stubs (stubgen) and their check.
if [ "${CPMSIM_WITH_PYTHON_TESTS:-0}" = 1 ]; then
  packages+=(python3-pytest python3-matplotlib python3-venv python3-setuptools python3-wheel
             python3-build mypy)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing packages and not root; run as root or install: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all Debian packages present"
fi
