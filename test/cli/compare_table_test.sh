#!/usr/bin/env bash
# The README's controller comparison tables are what scripts/compare-table.sh prints with this
# build (the three cases, the Monte Carlo one at its 200 robots): every line of the script's
# output appears in README.md, verbatim.
# Usage: compare_table_test.sh CPMSIM SOURCE_DIR
set -uo pipefail
BIN="$1"
SRC="$2"
out="$(bash "$SRC/scripts/compare-table.sh" "$BIN")" || { echo "FAIL the script failed"; exit 1; }
rows=0
fail=0
while IFS= read -r line; do
  [ -z "$line" ] && continue
  rows=$((rows + 1))
  if ! grep -qxF -- "$line" "$SRC/README.md"; then
    echo "FAIL not in README.md: $line"
    fail=1
  fi
done <<< "$out"
# Three tables: a title, the header, the rule and 11 laws each.
[ "$rows" -eq 42 ] || { echo "FAIL expected 42 lines, got $rows"; fail=1; }
[ $fail -eq 0 ] && echo "ok: the README's comparison tables are the tool's ($rows lines)"
exit $fail
