#!/usr/bin/env bash
# Crash-safe studies (study/journal.hpp): sweep and montecarlo journal each finished job beside
# their output (OUT.partial). Killed with SIGKILL at several moments, the same command with
# --resume completes to the bytes of an uninterrupted run; SIGTERM writes the finished rows,
# keeps the journal and exits 143; a journal of another study is refused (exit 2), and so is a
# new run over a journal left behind; a study that completes removes its journal. compare, tune
# and postures: run_journal_cli_test.sh.
# Usage: bash journal_cli_test.sh <path-to-cpmsim> <repo-root>
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup journal_cli "$@"
cd "$TMP" || exit 2

# 40 jobs of the paper's 4 s circle on 2 threads. The kills land at moments of the study's own
# progress, whatever the machine's speed: before the journal exists, and once it holds 1, 15 and
# 30 finished jobs (kill_after waits for that many rows, polling every 5 ms). The killed runs go
# one job at a time (--lanes 1: in lanes of 8, rows arrive 8 at once and the last batch could end
# before the kill); the reference and the resumed runs use the lanes, so the bytes also match
# across the widths.
sweep=(sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:40 --threads 2)
moments=(0 1 15 30)
if [ "$INSTRUMENTED" = 1 ]; then
  # Under the sanitizers (10-15 times slower): 12 runs of 1 s, killed twice.
  sweep=(sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:12 --set simulation.duration=1 --threads 2)
  moments=(0 5)
fi
# The journals here: two lines of head (journal_rows, kill_after of lib.sh), then one row a job.
head=2
"$BIN" "${sweep[@]}" --csv ref.csv --json ref.json >/dev/null 2>&1
result "sweep: the uninterrupted reference run" $?
check "sweep: a complete run leaves no journal" absent ref.csv.partial

for moment in "${moments[@]}"; do
  rm -f out.csv out.json out.csv.partial
  "$BIN" "${sweep[@]}" --lanes 1 --csv out.csv --json out.json >/dev/null 2>&1 &
  pid=$!
  kill_after KILL "$pid" out.csv.partial "$moment" $head
  killed=$?
  wait "$pid" 2>/dev/null
  kept=0
  [ -f out.csv.partial ] && kept=$(journal_rows out.csv.partial $head)
  run "${sweep[@]}" --resume out.csv --csv out.csv --json out.json
  [ $killed -eq 0 ] && absent ref.csv.partial && rc_is 0 && cmp -s out.csv ref.csv && cmp -s out.json ref.json && absent out.csv.partial
  result "sweep: SIGKILL with $kept finished jobs in the journal (at least $moment), then --resume: the reference's bytes, journal gone" $?
done

# SIGTERM (scancel, a time limit): the finished rows written, the journal kept, exit 143.
rm -f out.csv out.csv.partial
"$BIN" "${sweep[@]}" --lanes 1 --csv out.csv >/dev/null 2>"$ERR" &
pid=$!
kill_after TERM "$pid" out.csv.partial 3 $head
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] && [ -f out.csv ] && [ -f out.csv.partial ] && has "$ERR" "cancelled"
result "sweep: SIGTERM exits 143 (got $rc), writes the finished rows and keeps the journal" $?
# The journal alone (no results file) resumes too: --resume names it.
rm -f out.csv
run "${sweep[@]}" --resume out.csv.partial --csv out.csv
rc_is 0 && cmp -s out.csv ref.csv && absent out.csv.partial
result "sweep: --resume OUT.partial (the journal itself) completes to the reference's bytes" $?

# A journal left behind blocks a new run of the command (its rows would be lost): exit 2.
rm -f out.csv
"$BIN" "${sweep[@]}" --lanes 1 --csv out.csv >/dev/null 2>&1 &
pid=$!
kill_after KILL "$pid" out.csv.partial 2 $head
wait "$pid" 2>/dev/null
if [ -f out.csv.partial ]; then
  cp out.csv.partial kept.partial
  run "${sweep[@]}" --csv out.csv
  rc_is 2 && has "$ERR" "--resume out.csv.partial" && cmp -s out.csv.partial kept.partial && absent out.csv
  result "sweep: a new run over a journal left behind is refused (exit 2), the journal intact" $?
  # Another study (another seed, another swept value) may not resume from it.
  other=("${sweep[@]}")
  other[3]=robot.m4=0.3:2.4:40
  run "${other[@]}" --resume out.csv --csv out.csv
  rc_is 2 && has "$ERR" "a journal of another study" && cmp -s out.csv.partial kept.partial
  result "sweep: a journal of another study is refused (exit 2) and left as it was" $?
  # A line cut short by the kill is dropped, and the run goes on after the complete ones.
  printf 'job,0.3' >> out.csv.partial
  run "${sweep[@]}" --resume out.csv --csv out.csv
  rc_is 0 && cmp -s out.csv ref.csv
  result "sweep: a journal whose last line was cut resumes to the reference's bytes" $?
else
  bad "sweep: no journal left by a killed run"
fi

# montecarlo: the same machinery, with draws.
mc=(montecarlo "$SCN/montecarlo_payload.toml" --runs 40 --seed 3 --threads 2)
[ "$INSTRUMENTED" = 1 ] && mc=(montecarlo "$SCN/montecarlo_payload.toml" --runs 8 --seed 3 --threads 2 --set simulation.duration=1)
"$BIN" "${mc[@]}" --json mref.json >/dev/null 2>&1
result "montecarlo: the uninterrupted reference run" $?
rm -f m.json m.json.partial
"$BIN" "${mc[@]}" --lanes 1 --json m.json >/dev/null 2>&1 &
pid=$!
kill_after KILL "$pid" m.json.partial 4 $head
killed=$?
wait "$pid" 2>/dev/null
run "${mc[@]}" --resume m.json --json m.json
[ $killed -eq 0 ] && rc_is 0 && cmp -s m.json mref.json && absent m.json.partial
result "montecarlo: SIGKILL with 4 runs in the journal, then --resume: the reference's bytes" $?
run "${mc[@]}" --seed 4 --resume m.json --json m.json
rc_is 2
result "montecarlo: resuming a file of another seed is refused (exit 2)" $?

cli_test_finish
