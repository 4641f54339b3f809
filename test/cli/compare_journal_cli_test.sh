#!/usr/bin/env bash
# Crash-safe compare (study/journal.hpp's RunJournal): each finished run of the laws is kept in a
# journal beside the first output (OUT.partial). Killed with SIGKILL at several moments of its
# progress, the same command with --resume completes to the bytes of an uninterrupted run (JSON
# and CSV); SIGTERM writes the runs finished (complete: false, the finished and planned counts, no
# summary for a law none of whose draws ran), keeps the journal and exits 143; a journal of
# another run is refused (exit 2) and left as it was, and so is a new run over a journal left
# behind; a completed run removes its journal.
# Usage: bash compare_journal_cli_test.sh <path-to-cpmsim> <repo-root>
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup compare_journal_cli "$@"
cd "$TMP" || exit 2

# The journal: two lines of head (journal_rows, kill_after of lib.sh), then one run a line.
head=2
# The 10 laws of compare_montecarlo.toml on its plant and 3 drawn robots, 2 s of its circle: 40
# runs, about 2 s on 2 threads. The kills land once the journal holds 0 (before it exists), 6 and
# 30 runs.
cmp_args=(compare "$SCN/compare_montecarlo.toml" --runs 3 --seed 5 --set trajectory.duration=2)
moments=(0 6 30)
if [ "$INSTRUMENTED" = 1 ]; then
  # Under the sanitizers (10-15 times slower): 2 laws, 0.5 s, killed once.
  cmp_args=(compare "$SCN/compare_montecarlo.toml" --controllers pd_gravity,computed_torque --runs 3
            --seed 5 --set trajectory.duration=0.5)
  moments=(5)
fi
"$BIN" "${cmp_args[@]}" --threads 2 --json ref.json --csv ref.csv >/dev/null 2>&1
result "compare: the uninterrupted reference run" $?
check "compare: a complete run leaves no journal" absent ref.json.partial

for moment in "${moments[@]}"; do
  rm -f out.json out.csv out.json.partial
  "$BIN" "${cmp_args[@]}" --threads 2 --json out.json --csv out.csv >/dev/null 2>&1 &
  pid=$!
  kill_after KILL "$pid" out.json.partial "$moment" $head
  killed=$?
  wait "$pid" 2>/dev/null
  kept=0
  [ -f out.json.partial ] && kept=$(journal_rows out.json.partial $head)
  threads=2
  [ "$moment" = 6 ] && threads=1
  run "${cmp_args[@]}" --threads $threads --resume out.json --json out.json --csv out.csv
  read=$(sed -n 's/.*note: \([0-9]*\) runs read from the journal.*/\1/p' "$ERR")
  [ $killed -eq 0 ] && rc_is 0 && cmp -s out.json ref.json && cmp -s out.csv ref.csv &&
    absent out.json.partial && [ "${read:-0}" -eq "$kept" ]
  result "compare: SIGKILL with $kept runs in the journal (at least $moment), then --resume on $threads thread(s): the reference's JSON and CSV bytes, ${read:-0} runs read, journal gone" $?
done

# SIGTERM once the first run is in, one run at a time (the draws come after every law's nominal
# run, so none has started): the runs finished written, marked as a part, the laws without a
# summary of draws; the journal stays; exit 143.
rm -f out.json out.csv out.json.partial
"$BIN" "${cmp_args[@]}" --threads 1 --json out.json --csv out.csv >out.txt 2>"$ERR" &
pid=$!
kill_after TERM "$pid" out.json.partial 1 $head
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] && [ -f out.json.partial ] && has "$ERR" "--resume out.json.partial" &&
  [ "$(( $(lines out.csv) - 1 ))" -eq "$(journal_rows out.json.partial $head)" ] &&
  json out.json 'd["complete"] is False and d["jobs_finished"] == len(d["results"]) < d["jobs_planned"] and all(r["montecarlo"] is None for r in d["results"])' &&
  has out.txt "not started (interrupted)" && ! has out.txt "no run ended ok"
result "compare: SIGTERM exits 143 (got $rc), the runs finished written as a part (no summary of draws never run), the journal kept" $?
cp out.json.partial kept.partial
run "${cmp_args[@]}" --threads 2 --json out.json --csv out.csv
rc_is 2 && has "$ERR" "--resume out.json.partial" && cmp -s out.json.partial kept.partial
result "compare: a new run over a journal left behind is refused (exit 2), the journal intact" $?
other=("${cmp_args[@]}")
for i in "${!other[@]}"; do [ "${other[$i]}" = --seed ] && other[$((i + 1))]=6; done
run "${other[@]}" --threads 2 --resume out.json --json out.json --csv out.csv
rc_is 2 && has "$ERR" "a journal of another run" && cmp -s out.json.partial kept.partial
result "compare: a journal of another run (--seed) is refused (exit 2) and left as it was" $?
# A journal another version of cpmsim wrote (its first line names the version) is refused too.
sed '1s/(cpmsim [^,]*,/(cpmsim 0.0.1,/' kept.partial >old.json.partial
run "${cmp_args[@]}" --threads 2 --resume old.json.partial --json old.json
rc_is 2 && has "$ERR" "a journal of another run" && has "$ERR" "cpmsim 0.0.1" && absent old.json
result "compare: a journal of another cpmsim version is refused (exit 2)" $?
# --resume naming the CSV (an output the journal is kept beside) goes on from it too.
run "${cmp_args[@]}" --threads 2 --resume out.csv --json out.json --csv out.csv
rc_is 0 && cmp -s out.json ref.json && cmp -s out.csv ref.csv && absent out.json.partial
result "compare: --resume OUT.csv after SIGTERM: the reference's JSON and CSV bytes" $?

cli_test_finish
