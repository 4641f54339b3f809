# Sourced by the CLI tests that count checks (cli, mujoco_cli, robustness_cli, answers_cli,
# study_cli, sweep_cli):
#   source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
#   cli_test_setup NAME "$@"      # arguments: <path-to-cpmsim> <repo-root>
#   ... checks ...
#   cli_test_finish               # the count, and the exit status (1 when a check failed)
# cli_test_setup sets BIN and ROOT (absolute), SCN (the scenarios), TMP (removed at exit),
# OUT and ERR ($TMP/out, $TMP/err: what `run` captures), PY (Debian's Python 3, which has numpy).
# Checks: `check NAME COMMAND...` passes when the command succeeds, `result NAME STATUS` when
# STATUS is 0; a failure prints the first lines of $ERR. Helpers: run, rc_is, has, absent, lines,
# json, scenario; for the journals' tests journal_rows and kill_after.

cli_test_setup() {  # cli_test_setup NAME BIN ROOT
  local name=$1
  if [ $# -ne 3 ]; then
    echo "usage: bash ${name}.sh <path-to-cpmsim> <repo-root>" >&2
    exit 2
  fi
  if [ ! -x "$2" ]; then echo "$name: not executable: $2" >&2; exit 2; fi
  if [ ! -d "$3/scenarios" ]; then echo "$name: no scenarios folder: $3/scenarios" >&2; exit 2; fi
  PY=/usr/bin/python3
  if [ ! -x "$PY" ]; then
    echo "$name: needs Debian's Python 3 at $PY (apt-get install python3 python3-numpy)" >&2
    exit 2
  fi
  BIN="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
  ROOT="$(cd "$3" && pwd)"
  SCN="$ROOT/scenarios"
  TMP=$(mktemp -d "${TMPDIR:-/tmp}/cpmsim_${name}.XXXXXX")
  trap 'rm -rf "$TMP"' EXIT
  OUT="$TMP/out"
  ERR="$TMP/err"
  RC=0
  # 1 in the cli tests of a sanitized build (test/CMakeLists.txt), where a run is 10-15 times
  # slower: a check that only repeats code already run there (the same study on other threads, a
  # whole run where a short one takes the same branches) runs short or is left to the Release run.
  INSTRUMENTED=${CPMSIM_TEST_INSTRUMENTED:-0}
  checks=0
  failures=0
}

cli_test_finish() {
  echo "$checks checks, $failures failed"
  [ "$failures" -eq 0 ]
}

ok() { checks=$((checks + 1)); echo "ok   $1"; }
bad() {
  checks=$((checks + 1)); failures=$((failures + 1)); echo "FAIL $1"
  if [ -s "$ERR" ]; then sed 's/^/       stderr: /' "$ERR" | head -5; fi
}
check() {  # check NAME COMMAND...: passes when the command succeeds
  local name=$1; shift
  if "$@"; then ok "$name"; else bad "$name"; fi
}
result() {  # result NAME STATUS: passes when STATUS is 0
  if [ "$2" -eq 0 ]; then ok "$1"; else bad "$1"; fi
}
run() {  # run ARGS...: runs the CLI (at most 300 s), stdout to $OUT, stderr to $ERR, exit code to $RC
  timeout 300 "$BIN" "$@" >"$OUT" 2>"$ERR"
  RC=$?
}
rc_is() { [ "$RC" -eq "$1" ]; }
has() { grep -qF -- "$2" "$1"; }       # has FILE STRING
absent() { [ ! -e "$1" ]; }            # nothing at the path
lines() { wc -l <"$1" | tr -d ' '; }
json() {  # json FILE EXPRESSION: passes when the Python expression of d (the file's JSON) holds
  "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$1"
}
scenario() {  # scenario NAME TOML: writes $TMP/NAME.toml
  printf '%s\n' "$2" >"$TMP/$1.toml"
}
journal_rows() {  # journal_rows JOURNAL HEAD: the lines of JOURNAL after its HEAD lines of head
  echo $(( $(lines "$1") - $2 ))
}
# kill_after SIGNAL PID JOURNAL ROWS HEAD: sends SIGNAL to PID once JOURNAL (with HEAD lines of
# head) holds ROWS lines of finished work (0: at once), polling every 5 ms: a moment of the
# command's own progress, whatever the machine's speed. Returns 1 if the process ended first.
kill_after() {
  local signal=$1 pid=$2 journal=$3 n=$4 head=$5
  while [ "$n" -gt 0 ]; do
    if [ -f "$journal" ] && [ "$(journal_rows "$journal" "$head")" -ge "$n" ]; then break; fi
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.005
  done
  kill "-$signal" "$pid" 2>/dev/null
}
