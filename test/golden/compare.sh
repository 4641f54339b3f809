#!/usr/bin/env bash
# The CLI's outputs against the committed ones (test/golden/expected: the JSON files whole,
# SHA256SUMS for every file, CSV traces included): byte for byte. Run by ctest as
#   bash compare.sh <cpmsim binary> <repo root>
# and, to take the current outputs as the new reference after a deliberate change,
#   bash compare.sh <cpmsim binary> <repo root> --regenerate
set -uo pipefail
# Absolute paths: the scenario files are named in the JSON outputs as given.
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROOT=$(cd "$2" && pwd)
EXP="$ROOT/test/golden/expected"
TMP=$(mktemp -d "${TMPDIR:-/tmp}/cpmsim_golden.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
bash "$ROOT/test/golden/outputs.sh" "$BIN" "$ROOT" "$TMP/out" || { echo "FAIL: outputs.sh"; exit 1; }
sums() { (cd "$1" && find . -type f | LC_ALL=C sort | xargs sha256sum); }
if [ "${3:-}" = "--regenerate" ]; then
  rm -rf "$EXP" && mkdir -p "$EXP"
  (cd "$TMP/out" && find . -name '*.json' | xargs -I{} cp --parents {} "$EXP/")
  sums "$TMP/out" >"$EXP/SHA256SUMS"
  echo "regenerated $(wc -l <"$EXP/SHA256SUMS") outputs in $EXP"
  exit 0
fi
sums "$TMP/out" >"$TMP/SHA256SUMS"
passed=0
failed=0
while read -r sum name; do
  got=$(grep -F "  $name" "$TMP/SHA256SUMS" | awk '{print $1}')
  if [ "$got" = "$sum" ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL $name differs from the committed output${got:+ (sha256 $got)}${got:- (not written)}"
    if [[ "$name" == *.json ]] && [ -f "$TMP/out/$name" ]; then
      diff -u "$EXP/$name" "$TMP/out/$name" | head -20
    fi
  fi
done <"$EXP/SHA256SUMS"
extra=$(comm -13 <(awk '{print $2}' "$EXP/SHA256SUMS" | LC_ALL=C sort) <(awk '{print $2}' "$TMP/SHA256SUMS" | LC_ALL=C sort))
if [ -n "$extra" ]; then echo "FAIL outputs not in the reference: $extra"; failed=$((failed + 1)); fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
