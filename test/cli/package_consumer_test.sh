#!/usr/bin/env bash
# Installs cpmsim from the build tree into a temporary prefix, builds the examples as a
# separate project with find_package(cpmsim), and runs one.
set -euo pipefail
build_dir="$1"
source_dir="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
cmake -S "$source_dir/examples" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/build" >/dev/null
"$tmp/build/example_01_circle_tracking"
test -f "$tmp/prefix/include/cpmsim/cpmsim.hpp"
test -x "$tmp/prefix/bin/cpmsim"
echo "package consumer: find_package(cpmsim) build and run OK"
