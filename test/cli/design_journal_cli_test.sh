#!/usr/bin/env bash
# Crash-safe design search (study/design_journal.hpp): `design` keeps a memo of its evaluations
# beside its first output (OUT.partial). Killed with SIGKILL at several moments, the same command
# with --resume completes to the bytes of an uninterrupted run; the resumed run reads the
# evaluations from the journal (a value changed in it shows in the outputs); SIGTERM and Ctrl-C
# write nothing, keep the journal and exit 143 and 130; a journal of another search is refused
# (exit 2) and left as it was, and so is a new run over a journal left behind; --resume without a
# journal runs the whole search; a line cut by the kill is dropped.
# Usage: bash design_journal_cli_test.sh <path-to-cpmsim> <repo-root>
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup design_journal_cli "$@"
cd "$TMP" || exit 2

# 16 designs x 6 generations at a 6 cm grid: 113 evaluations, about 1 s on 2 threads; the box
# holds infeasible designs too (a path outside the usable workspace: NaN scores in the journal).
# The kills land at moments of the search's own progress, whatever the machine's speed: before the journal
# exists, and once it holds 10, 45 and 90 evaluations (kill_after polls every 5 ms).
search=(design "$SCN/paper_circle.toml" --vary robot.L1=0.2:0.65 --vary robot.L2=0.1:0.5
        --objectives workspace_volume,peak_force --population 16 --generations 6 --resolution 0.06)
moments=(0 10 45 90)
some=20  # the evaluations in the journal when the other checks kill a run
if [ "$INSTRUMENTED" = 1 ]; then
  # Under the sanitizers (10-15 times slower): 8 designs x 3 generations, killed twice.
  search=(design "$SCN/paper_circle.toml" --vary robot.L1=0.2:0.65 --vary robot.L2=0.1:0.5
          --objectives workspace_volume,peak_force --population 8 --generations 3 --resolution 0.06)
  moments=(0 12)
  some=10
fi
design=("${search[@]}" --threads 2)
# The journal: two lines of head (journal_rows, kill_after of lib.sh), then one evaluation a line.
head=2
# killed_run N: a run with --json out.json --csv out.csv killed with SIGKILL once its journal
# holds N evaluations; returns 1 if it ended first.
killed_run() {
  rm -rf out.json out.csv out.json.partial
  "$BIN" "${design[@]}" --json out.json --csv out.csv >/dev/null 2>&1 &
  local pid=$!
  kill_after KILL "$pid" out.json.partial "$1" $head
  local killed=$?
  wait "$pid" 2>/dev/null
  return $killed
}

t0=$SECONDS
"$BIN" "${design[@]}" --json ref.json --csv ref.csv >ref.out 2>&1
result "design: the uninterrupted reference run" $?
check "design: a complete run leaves no journal" absent ref.json.partial

for moment in "${moments[@]}"; do
  killed_run "$moment"
  killed=$?
  kept=0
  [ -f out.json.partial ] && kept=$(journal_rows out.json.partial $head)
  # Nothing half-written under the outputs' names.
  [ $killed -eq 0 ] && absent out.json && absent out.csv
  result "design: SIGKILL with $kept evaluations in the journal (at least $moment) leaves no output" $?
  if [ "$moment" = "${moments[-1]}" ]; then
    # feasible 0, then the violation, then NaN for each objective
    grep -Eq '^[^,]+,[^,]+,0,0x[0-9a-f.p+-]+,-?nan,-?nan$' out.json.partial
    result "design: the journal holds infeasible designs, their NaN scores as written" $?
  fi
  # One resume on 1 thread: the bytes do not depend on the thread count either.
  threads=2
  [ "$moment" = 45 ] && threads=1
  run "${search[@]}" --threads $threads --resume out.json.partial --json out.json --csv out.csv
  resumed=$(sed -n 's/.* evaluations (\([0-9]*\) read from the journal .*/\1/p' "$OUT")
  rc_is 0 && cmp -s out.json ref.json && cmp -s out.csv ref.csv && absent out.json.partial &&
    [ "${resumed:-0}" -ge "$kept" ]
  result "design: then --resume on $threads thread(s): the reference's JSON and CSV bytes, ${resumed:-0} evaluations read, journal gone" $?
done

# The resumed search reads its evaluations rather than computing them again: the scenario's own
# design is the first evaluated, so its line changed in the journal changes the JSON's baseline.
if killed_run $some && [ -f out.json.partial ]; then
  base=$(sed -n 3p out.json.partial)
  # Fields: L1, L2, feasible, violation, workspace_volume, peak_force (hex floats); peak_force 0x1p+5 = 32 N.
  changed=$(printf '%s' "$base" | awk -F, 'BEGIN { OFS = "," } { $6 = "0x1p+5"; print }')
  cp out.json.partial kept.partial
  awk -v line="$changed" 'NR == 3 { print line; next } { print }' kept.partial >out.json.partial
  run "${design[@]}" --resume out.json --json out.json
  rc_is 0 && json out.json "d['baseline']['design'] == {'robot.L1': 0.5, 'robot.L2': 0.373} and d['baseline']['objectives']['peak_force'] == 32.0"
  result "design --resume reads the journal's evaluations (its baseline line, changed to 32 N, is the JSON's)" $?
else
  bad "design: no journal left by a run killed at $some evaluations"
fi

# SIGTERM (scancel, a time limit) and Ctrl-C: nothing written, the journal kept, exit 143 and 130.
for sig in TERM INT; do
  rm -f out.json out.csv out.json.partial
  "$BIN" "${design[@]}" --json out.json --csv out.csv >/dev/null 2>"$ERR" &
  pid=$!
  kill_after $sig "$pid" out.json.partial $some $head
  wait "$pid"
  rc=$?
  want=143
  [ $sig = INT ] && want=130
  [ "$rc" -eq $want ] && absent out.json && absent out.csv && [ -f out.json.partial ] &&
    has "$ERR" "design interrupted" && has "$ERR" "--resume out.json.partial"
  result "design: SIG$sig exits $want (got $rc), writes nothing and keeps the journal" $?
done
run "${design[@]}" --resume out.json --json out.json --csv out.csv
rc_is 0 && cmp -s out.json ref.json && cmp -s out.csv ref.csv && absent out.json.partial
result "design: --resume OUT after Ctrl-C completes to the reference's bytes" $?

# A journal left behind: a new run is refused, and so is another search's --resume (exit 2), the
# journal intact; a line cut short by the kill is dropped.
if killed_run $some && [ -f out.json.partial ]; then
  cp out.json.partial kept.partial
  run "${design[@]}" --json out.json --csv out.csv
  rc_is 2 && has "$ERR" "out.json.partial: the journal of an unfinished run" && has "$ERR" "--resume out.json.partial" &&
    cmp -s out.json.partial kept.partial && absent out.json
  result "design: a new run over a journal left behind is refused (exit 2), the journal intact" $?
  run "${design[@]}" --seed 2 --resume out.json.partial --json out.json --csv out.csv
  rc_is 2 && has "$ERR" "out.json.partial: a journal of another design search" && cmp -s out.json.partial kept.partial && absent out.json
  result "design --seed 2: a journal of another seed is refused (exit 2), named, left as it was" $?
  other=("${design[@]}")
  other[3]=robot.L1=0.2:0.6
  run "${other[@]}" --resume out.json.partial --json out.json --csv out.csv
  rc_is 2 && has "$ERR" "a journal of another design search" && cmp -s out.json.partial kept.partial
  result "design: a journal of another --vary is refused (exit 2)" $?
  run "${design[@]}" --resume elsewhere.partial --json out.json --csv out.csv
  rc_is 2 && has "$ERR" "--resume elsewhere.partial: expected this search's journal, out.json.partial"
  result "design --resume of a file that is not this search's journal: exit 2, both named" $?
  # A complete line that is no evaluation of this search: refused, its line named.
  awk 'NR == 4 { print "0x1p-1,garbage,1,0x0p+0,0x1p+0,0x1p+5"; next } { print }' kept.partial >out.json.partial
  run "${design[@]}" --resume out.json.partial --json out.json --csv out.csv
  rc_is 2 && has "$ERR" "out.json.partial:4: field 2 'garbage' is not a number" && absent out.json
  result "design: a journal line that is not an evaluation is refused (exit 2), file and line named" $?
  cp kept.partial out.json.partial
  printf '0x1.0a3d70a3d70a4p-1,0x1.7' >>out.json.partial
  run "${design[@]}" --resume out.json.partial --json out.json --csv out.csv
  rc_is 0 && cmp -s out.json ref.json && cmp -s out.csv ref.csv
  result "design: a journal whose last line was cut resumes to the reference's bytes" $?
else
  bad "design: no journal left by a run killed at $some evaluations"
fi
# A journal that is no design journal (a sweep's, say) is refused, named.
printf '# cpmsim study journal 1: 0123456789abcdef (cpmsim 0, x.toml)\nx\n' >out.json.partial
run "${design[@]}" --resume out.json --json out.json
rc_is 2 && has "$ERR" "out.json.partial: not a cpmsim design journal"
result "design --resume over a file that is no design journal: exit 2, named" $?
rm -f out.json.partial

# --resume with no journal yet (the first attempt of a job script): a note, the whole search.
rm -f out.json out.csv
run "${design[@]}" --resume out.json --json out.json --csv out.csv
rc_is 0 && has "$ERR" "no journal out.json.partial yet; running the whole search" && cmp -s out.json ref.json && absent out.json.partial
result "design --resume without a journal: a note, then the reference's bytes" $?
# And with no output file there is no journal to resume.
run "${design[@]}" --resume x.partial
rc_is 2 && has "$ERR" "--resume x.partial: this search writes no file"
result "design --resume without an output: exit 2" $?
# A bad option leaves no journal behind.
run design "$SCN/paper_circle.toml" --vary robot.L1=0.35:0.65 --objectives workspace_volume,peak_force \
  --population 10 --json bad.json
rc_is 2 && absent bad.json.partial && absent bad.json
result "design with a bad option: exit 2, no journal made" $?
echo "design journal checks took $((SECONDS - t0)) s"

cli_test_finish
