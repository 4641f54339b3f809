#!/usr/bin/env bash
# The README's "Closing the loop" tables are what scripts/closed-loop-table.sh prints with this
# build: every line of the script's output appears in README.md, verbatim.
# Usage: closed_loop_table_test.sh CPMSIM SOURCE_DIR
set -uo pipefail
BIN="$1"
SRC="$2"
out="$(bash "$SRC/scripts/closed-loop-table.sh" "$BIN")" || { echo "FAIL the script failed"; exit 1; }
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
# The parameters' table (header, rule, 10 rows) and the loop's (header, rule, 12 rows).
[ "$rows" -eq 26 ] || { echo "FAIL expected 26 lines, got $rows"; fail=1; }
[ $fail -eq 0 ] && echo "ok: the README's closed-loop tables are the tool's ($rows lines)"
exit $fail
