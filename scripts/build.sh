#!/usr/bin/env bash
# Configures and builds cpmsim (Release) in build/ at the top of the repository.
# Usage: build.sh [--target NAME]... [CMAKE_OPTION]...
#   --target NAME  builds only NAME and what it needs (repeatable; default: everything the
#                  configuration enables); the other arguments go to the configure step.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
targets=()
cmake_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --target)
      [ $# -ge 2 ] || { echo "build.sh: --target needs a name" >&2; exit 2; }
      targets+=(--target "$2")
      shift 2
      ;;
    *)
      cmake_args+=("$1")
      shift
      ;;
  esac
done
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/web-deps.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release ${cmake_args[@]+"${cmake_args[@]}"}
cmake --build "$root/build" -j "$(nproc)" ${targets[@]+"${targets[@]}"}
