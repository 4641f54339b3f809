#!/usr/bin/env bash
# The overall progress bar of long commands: drawn on stderr when it is a terminal (run under
# util-linux `script`, which gives the command a pty), never otherwise; the outputs are the
# same bytes either way.
# Usage: progress_cli_test.sh <cpmsim binary> <repo root>
set -euo pipefail
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROOT=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$ROOT"
fail() { echo "FAIL: $*" >&2; exit 1; }
# A declared dependency (scripts/install-deps.sh: bsdutils), so its absence fails the test.
command -v script >/dev/null 2>&1 || fail "util-linux's script is missing (apt-get install bsdutils)"
# Under a terminal: stdout to a file (not the terminal), stderr on the pty, captured by script.
on_tty() {  # <typescript> <stdout file> <command...>
  local ts=$1 out=$2
  shift 2
  script -qec "$(printf '%q ' "$@") > $(printf '%q' "$out")" "$ts" </dev/null >/dev/null
}
# sweep: 4 jobs, one bar with the jobs done of the total and the current job's label.
args=(sweep scenarios/line.toml --set controller.type=pd,pd_gravity --set robot.m4=0.5,1.0 --threads 1)
on_tty "$TMP/sweep.ts" "$TMP/sweep_tty.out" "$BIN" "${args[@]}" --csv "$TMP/sweep_tty.csv"
"$BIN" "${args[@]}" --csv "$TMP/sweep_plain.csv" > "$TMP/sweep_plain.out" 2> "$TMP/sweep_plain.err"
tr '\r' '\n' < "$TMP/sweep.ts" > "$TMP/sweep.lines"
grep -q '4/4' "$TMP/sweep.lines" || fail "sweep: no 4/4 on the terminal: $(cat "$TMP/sweep.lines")"
grep -q 'sweep job 3 (4/4)' "$TMP/sweep.lines" || fail "sweep: no job label: $(cat "$TMP/sweep.lines")"
grep -q '100%' "$TMP/sweep.lines" || fail "sweep: no 100%"
grep -q '\[##############################\]' "$TMP/sweep.lines" || fail "sweep: no full bar"
# Only one bar: the line ends once (one newline after the bar's last draw).
[ "$(grep -c 'done in' "$TMP/sweep.lines")" -eq 1 ] || fail "sweep: more than one bar ended"
cmp "$TMP/sweep_tty.csv" "$TMP/sweep_plain.csv" || fail "sweep: the CSV differs under a terminal"
# Without a terminal nothing is drawn.
if grep -qE 's left|done in|\[#' "$TMP/sweep_plain.err"; then fail "sweep: a bar without a terminal"; fi
# postures --tune: one bar over the 8 searches and the 8 runs, labelled by posture.
# Half a second of the circle (settle_time is 0.3 s): the bar's labels and counts are the same as
# over the whole run, at a sixteenth of the cost (the test runs under the sanitizers too).
pargs=(postures scenarios/pd_circle.toml --tune --threads 2 --set simulation.duration=0.5)
on_tty "$TMP/post.ts" "$TMP/post_tty.out" "$BIN" "${pargs[@]}" --json "$TMP/post_tty.json"
tr '\r' '\n' < "$TMP/post.ts" > "$TMP/post.lines"
# The bar redraws at most every 100 ms, so which searches' labels it shows depends on the
# machine's speed (one search of the 1 s run can be shorter): some search's, of the form it has.
grep -qE 'posture [1-8]/8: tuning pd' "$TMP/post.lines" || fail "postures: no label 'posture N/8: tuning pd...'"
grep -q 'posture [1-8]/8: run' "$TMP/post.lines" || fail "postures: no label of the runs"
grep -q 's left' "$TMP/post.lines" || fail "postures: no time left"
[ "$(grep -c 'done in' "$TMP/post.lines")" -eq 1 ] || fail "postures: not one bar for the command"
# The same study without a terminal: no bar, the same results (wall times aside) and the same
# summary. Left to the Release run under the sanitizers (test/CMakeLists.txt sets
# CPMSIM_TEST_INSTRUMENTED=1), where it would only repeat the 24 s study just run.
if [ "${CPMSIM_TEST_INSTRUMENTED:-0}" = 1 ]; then echo "progress_cli: ok"; exit 0; fi
"$BIN" "${pargs[@]}" --json "$TMP/post_plain.json" > "$TMP/post_plain.out" 2> "$TMP/post_plain.err"
if grep -qE 's left|done in|\[#' "$TMP/post_plain.err"; then fail "postures: a bar without a terminal"; fi
strip() { /usr/bin/python3 -c 'import json,sys
def s(v):
    if isinstance(v, dict): return {k: s(x) for k, x in v.items() if not (k.startswith("seconds") or k == "wall_time")}
    if isinstance(v, list): return [s(x) for x in v]
    return v
print(json.dumps(s(json.load(open(sys.argv[1]))), sort_keys=True))' "$1"; }
[ "$(strip "$TMP/post_tty.json")" = "$(strip "$TMP/post_plain.json")" ] || fail "postures: JSON differs"
cmp "$TMP/post_tty.out" "$TMP/post_plain.out" || fail "postures: stdout differs"
echo "progress_cli: ok"
