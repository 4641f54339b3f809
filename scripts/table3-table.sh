#!/usr/bin/env bash
# The README's Table 3: the table `cpmsim table3` prints (its header, rule and four rows), without
# the title above it and the sentences below it.
# Usage: table3-table.sh [CPMSIM]   (default build/cpmsim).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup table3-table.sh "${1:-}"
"$cli" table3 | awk '/^controller / && !done {p = 1} p && NF == 0 {p = 0; done = 1} p'
