#!/usr/bin/env bash
# A documented table is what its script prints with this build: every non-empty line of the
# script's output appears verbatim in the page that shows it, and there are as many lines as the
# table has.
# Usage: readme_table_test.sh CPMSIM SOURCE_DIR SCRIPT LINES PAGE
#   PAGE: the Markdown file, relative to SOURCE_DIR (README.md, docs/real-robot.md, ...).
#   SCRIPT: a script of scripts/ taking CPMSIM (real-robot-table.sh: header, rule, 16 rows = 18;
#   closed-loop-table.sh: the parameters' table, header, rule, 10 rows, and the loop's, header,
#   rule, 12 rows = 26; compare-table.sh: three tables of a title, header, rule, 11 laws = 42;
#   stability-table.sh: header, rule, one row per shipped scenario = 21).
set -uo pipefail
BIN="$1"
SRC="$2"
SCRIPT="$3"
LINES="$4"
PAGE="${5:?readme_table_test.sh: the page (README.md, docs/...) is missing}"
out="$(bash "$SRC/scripts/$SCRIPT" "$BIN")" || { echo "FAIL scripts/$SCRIPT failed"; exit 1; }
rows=0
fail=0
while IFS= read -r line; do
  [ -z "$line" ] && continue
  rows=$((rows + 1))
  if ! grep -qxF -- "$line" "$SRC/$PAGE"; then
    echo "FAIL not in $PAGE: $line"
    fail=1
  fi
done <<< "$out"
[ "$rows" -eq "$LINES" ] || { echo "FAIL expected $LINES lines from scripts/$SCRIPT, got $rows"; fail=1; }
[ $fail -eq 0 ] && echo "ok: the table of scripts/$SCRIPT in $PAGE is the tool's ($rows lines)"
exit $fail
