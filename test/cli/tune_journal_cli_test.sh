#!/usr/bin/env bash
# Crash-safe tune and postures (study/journal.hpp's RunJournal): every run of their searches is
# kept in a journal beside the first output (OUT.partial). Killed with SIGKILL at several moments
# of their progress, the same command with --resume completes to the bytes of an uninterrupted
# run (tune's JSON but for its wall_time line, which differs between any two runs); SIGTERM
# writes what finished (complete: false, the finished and planned counts), keeps the journal and
# exits 143; a journal of another run or command is refused (exit 2) and left as it was, and so is
# a new run over a journal left behind; a completed run removes its journal.
# Usage: bash tune_journal_cli_test.sh <path-to-cpmsim> <repo-root>
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup tune_journal_cli "$@"
cd "$TMP" || exit 2

# The journal: two lines of head (journal_rows, kill_after of lib.sh), then one run a line.
head=2
# The paper's four laws tuned on the paper's circle: 98 runs, about 3 s on 2 threads. The kills
# land once the journal holds 0 (before it exists), 15 and 60 runs.
# --threads apart: a resume runs on another count.
tune=(tune "$SCN/paper_circle.toml")
moments=(0 15 60)
if [ "$INSTRUMENTED" = 1 ]; then
  # Under the sanitizers (10-15 times slower): one law (27 runs), killed once.
  tune=(tune "$SCN/paper_circle.toml" --controller pd_gravity)
  moments=(10)
fi
# same_tune A B: the same bytes but for the wall time (the only line that differs between runs).
same_tune() { cmp -s <(grep -v '"wall_time"' "$1") <(grep -v '"wall_time"' "$2"); }

"$BIN" "${tune[@]}" --threads 2 --json ref.json >/dev/null 2>&1
rc=$?
[ $rc -eq 0 ] || [ $rc -eq 4 ]
result "tune: the uninterrupted reference run (exit $rc)" $?
check "tune: a complete run leaves no journal" absent ref.json.partial
for moment in "${moments[@]}"; do
  rm -f out.json out.json.partial
  "$BIN" "${tune[@]}" --threads 2 --json out.json >/dev/null 2>&1 &
  pid=$!
  kill_after KILL "$pid" out.json.partial "$moment" $head
  killed=$?
  wait "$pid" 2>/dev/null
  kept=0
  [ -f out.json.partial ] && kept=$(journal_rows out.json.partial $head)
  # One resume on 1 thread: the bytes do not depend on the thread count either.
  threads=2
  [ "$moment" = 15 ] && threads=1
  run "${tune[@]}" --threads $threads --resume out.json --json out.json
  read=$(sed -n 's/.*note: \([0-9]*\) runs read from the journal.*/\1/p' "$ERR")
  [ $killed -eq 0 ] && absent out.json.partial && { rc_is 0 || rc_is 4; } && same_tune out.json ref.json &&
    [ "${read:-0}" -ge "$kept" ]
  result "tune: SIGKILL with $kept runs in the journal (at least $moment), then --resume on $threads thread(s): the reference's bytes, ${read:-0} runs read, journal gone" $?
done

# SIGTERM: the searches that ended are written, marked as a part; the journal stays; exit 143.
rm -f out.json out.json.partial
"$BIN" "${tune[@]}" --threads 2 --json out.json >/dev/null 2>"$ERR" &
pid=$!
kill_after TERM "$pid" out.json.partial 5 $head
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] && [ -f out.json.partial ] && has "$ERR" "--resume out.json.partial" &&
  json out.json 'd["complete"] is False and d["jobs_finished"] == len(d["results"]) and d["jobs_planned"] >= 1 and d["jobs_finished"] < d["jobs_planned"]'
result "tune: SIGTERM exits 143 (got $rc), the JSON a part (complete false, finished < planned), the journal kept" $?
cp out.json.partial kept.partial
# A new run over it is refused (its runs would be lost), and so is another tune's resume.
run "${tune[@]}" --threads 2 --json out.json
rc_is 2 && has "$ERR" "--resume out.json.partial" && cmp -s out.json.partial kept.partial
result "tune: a new run over a journal left behind is refused (exit 2), the journal intact" $?
run "${tune[@]}" --threads 2 --spec 2e-4 --resume out.json --json out.json
rc_is 2 && has "$ERR" "a journal of another run" && cmp -s out.json.partial kept.partial
result "tune: a journal of another option set (--spec) is refused (exit 2) and left as it was" $?
# A line cut short by the kill is dropped, and the run goes on after the complete ones.
printf 'pd kp=0x1p+1' >>out.json.partial
run "${tune[@]}" --threads 2 --resume out.json.partial --json out.json
{ rc_is 0 || rc_is 4; } && same_tune out.json ref.json && absent out.json.partial
result "tune: --resume of the journal itself, its last line cut: the reference's bytes" $?

# A bad option ends the command before any run: no journal is left to block the next one.
run "${tune[@]}" --threads 2 --tolerance 2 --json bad.json
rc_is 2 && has "$ERR" "--tolerance" && absent bad.json.partial && absent bad.json
result "tune: a bad --tolerance exits 2 and leaves no journal" $?

# postures: the 8 postures' runs (about 1 s on 2 threads).
postures=(postures "$SCN/paper_circle.toml")
[ "$INSTRUMENTED" = 1 ] && postures=(postures "$SCN/paper_circle.toml" --set trajectory.duration=1)
"$BIN" "${postures[@]}" --threads 2 --json pref.json >/dev/null 2>&1
rc=$?
[ $rc -eq 0 ] && absent pref.json.partial
result "postures: the uninterrupted reference run (exit $rc), no journal left" $?
rm -f p.json p.json.partial
"$BIN" "${postures[@]}" --threads 2 --json p.json >/dev/null 2>&1 &
pid=$!
kill_after KILL "$pid" p.json.partial 2 $head
killed=$?
wait "$pid" 2>/dev/null
kept=$(journal_rows p.json.partial $head 2>/dev/null || echo 0)
run "${postures[@]}" --threads 2 --resume p.json --json p.json
[ $killed -eq 0 ] && rc_is 0 && cmp -s p.json pref.json && absent p.json.partial
result "postures: SIGKILL with $kept runs in the journal (at least 2), then --resume: the reference's bytes" $?
rm -f p.json p.json.partial
"$BIN" "${postures[@]}" --threads 1 --json p.json >/dev/null 2>"$ERR" &
pid=$!
kill_after TERM "$pid" p.json.partial 2 $head
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] && [ -f p.json.partial ] &&
  json p.json 'd["complete"] is False and d["jobs_planned"] == 8 and d["jobs_finished"] == len(d["results"]) < 8 and d["best"] is None'
result "postures: SIGTERM exits 143 (got $rc), the JSON a part (complete false, no best), the journal kept" $?
# A journal of another command (tune's) is refused.
cp kept.partial p.json.partial
run "${postures[@]}" --threads 2 --resume p.json --json p.json
rc_is 2 && has "$ERR" "not a cpmsim journal of this command" && cmp -s p.json.partial kept.partial
result "postures: a tune's journal is refused (exit 2) and left as it was" $?

cli_test_finish
