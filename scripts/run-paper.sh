#!/usr/bin/env bash
# The main job: builds cpmsim and runs the paper's experiment (Section 5, Table 3), writing
# out/table3.json, one trace per controller in out/table3/ and the HTML report out/report.html.
# It builds the command-line tool and the libraries it links, nothing else (no tests, benchmarks
# or examples), without turning them off in build/'s configuration: scripts/test.sh, which
# builds everything in the same build/, finds its options as it left them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/build.sh" --target cpmsim_cli -DCPMSIM_BUILD_CLI=ON
mkdir -p "$root/out"
"$root/build/cpmsim" table3 --json "$root/out/table3.json" --csv-dir "$root/out/table3" \
  --report "$root/out/report.html"
echo "wrote $root/out/table3.json, $root/out/table3/*.csv and $root/out/report.html"
