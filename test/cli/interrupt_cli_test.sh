#!/usr/bin/env bash
# Ctrl-C (SIGINT) in the middle of every study command: exit 130, the message on stderr, and what
# finished written, complete and readable (a study's finished rows, marked as a part), or
# nothing at all (size). sweep's own interruption and --resume are sweep_cli's; the journals'
# resumes are journal_cli's, tune_journal_cli's and compare_journal_cli's.
# Run by ctest as: bash interrupt_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup interrupt_cli_test "$@"

# interrupt NAME ARGS...: runs the CLI in the background, sends SIGINT a while later (a second;
# three under the sanitizers, where a job is 10-15 times slower: a few jobs done) and waits; RC is its exit code, 0 if it had ended before the signal (a study too short
# for the test: it fails, saying so).
interrupt() {
  local name=$1
  shift
  "$BIN" "$@" >"$TMP/$name.out" 2>"$TMP/$name.err" &
  local pid=$!
  if [ "$INSTRUMENTED" = 1 ]; then sleep 3; else sleep 1; fi
  if kill -INT $pid 2>/dev/null; then
    wait $pid
    RC=$?
  else
    wait $pid
    echo "cpmsim $1 ended before the interrupt" >>"$TMP/$name.err"
    RC=0
  fi
  ERR="$TMP/$name.err"
}
# rows FILE: data rows of a CSV file
rows() { echo $(($(wc -l <"$1") - 1)); }

MC="$SCN/montecarlo_payload.toml"
interrupt mc montecarlo "$MC" --runs 300 --threads 1 --csv "$TMP/mc.csv" --json "$TMP/mc.json"
n=$(rows "$TMP/mc.csv" 2>/dev/null || echo 0)
[ $RC -eq 130 ] && has "$ERR" "montecarlo cancelled" && [ "$n" -gt 0 ] && [ "$n" -lt 300 ] &&
  json "$TMP/mc.json" "len(d['results']) == $n and d['complete'] is False and d['jobs_finished'] == $n and d['jobs_planned'] == 300" &&
  has "$TMP/mc.out" "of 300 run in"
result "montecarlo: exit 130, its $n finished rows in the CSV and the JSON (marked as a part of 300), the rate over those" $?

interrupt cmp compare "$MC" --controllers pd_gravity,computed_torque --runs 150 --threads 1 \
  --csv "$TMP/cmp.csv" --json "$TMP/cmp.json"
n=$(rows "$TMP/cmp.csv" 2>/dev/null || echo 0)
[ $RC -eq 130 ] && has "$ERR" "compare cancelled" && [ "$n" -gt 0 ] && [ -s "$TMP/cmp.json" ] &&
  json "$TMP/cmp.json" "d['schema'] == 'cpmsim-compare/2' and d['complete'] is False and d['jobs_finished'] == $n and d['jobs_planned'] == 604"
result "compare: exit 130, the $n runs finished in the CSV and a whole JSON" $?

# The rsme objective (NLopt COBYLA): about 3 s of work on a fast machine, where the paper's
# procedure for the four laws ended before the interrupt.
interrupt tune tune "$SCN/paper_circle.toml" --controller all --objective rsme --threads 1 --json "$TMP/tune.json"
[ $RC -eq 130 ] && has "$ERR" "tune cancelled" &&
  json "$TMP/tune.json" "d.get('cancelled') is True and len(d['results']) < 4"
result "tune: exit 130, the controllers tuned so far in the JSON, marked cancelled" $?

interrupt post postures "$SCN/paper_circle.toml" --tune --threads 1 --json "$TMP/post.json"
[ $RC -eq 130 ] && has "$ERR" "postures cancelled" && [ -f "$TMP/post.json.partial" ] &&
  json "$TMP/post.json" "d['complete'] is False and d['jobs_planned'] == 8 and d['jobs_finished'] == len(d['results']) < 8 and d['best'] is None"
result "postures: exit 130, a whole JSON of the postures' runs finished (none before the 8 searches end), marked as a part, the journal kept" $?

interrupt size size "$MC" --set controller.type=pd_feedforward --runs 20 --threads 1 \
  --json "$TMP/size.json"
[ $RC -eq 130 ] && has "$ERR" "cancelled" && [ ! -e "$TMP/size.json" ]
result "size: exit 130 and no JSON of an unfinished search" $?

cli_test_finish
