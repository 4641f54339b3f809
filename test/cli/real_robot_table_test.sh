#!/usr/bin/env bash
# The README's "A real robot" table is what scripts/real-robot-table.sh prints with this build:
# every row of the script's output appears in README.md, verbatim.
# Usage: real_robot_table_test.sh CPMSIM SOURCE_DIR
set -uo pipefail
BIN="$1"
SRC="$2"
out="$(bash "$SRC/scripts/real-robot-table.sh" "$BIN")" || { echo "FAIL the script failed"; exit 1; }
rows=0
fail=0
while IFS= read -r line; do
  rows=$((rows + 1))
  if ! grep -qxF -- "$line" "$SRC/README.md"; then
    echo "FAIL not in README.md: $line"
    fail=1
  fi
done <<< "$out"
[ "$rows" -eq 18 ] || { echo "FAIL expected 18 lines (header, rule, 16 rows), got $rows"; fail=1; }
[ $fail -eq 0 ] && echo "ok: the README's real-robot table is the tool's ($rows lines)"
exit $fail
