#!/usr/bin/env bash
# sweep and montecarlo over MPI ranks: `mpirun -np 2` writes the same bytes as one process, and
# rank 0 journals the rows it gathers: after SIGKILL of one rank, the same command with --resume
# (with or without mpirun) writes the bytes of the uninterrupted run. Added
# by ctest only to a build with MPI (CPMSIM_WITH_MPI), whose configure found mpirun, so that the
# test runs wherever the feature exists and never passes without running. Run by ctest as:
#   bash mpi_cli_test.sh <cpmsim binary> <repo root> <mpirun>
set -u
MPIEXEC=${3:-}
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup mpi_cli_test "${@:1:2}"
[ -x "$MPIEXEC" ] || { echo "mpi_cli_test: mpirun is not executable: '$MPIEXEC'" >&2; exit 2; }
MPIRUN=("$MPIEXEC" --oversubscribe -np 2)
[ "$(id -u)" -eq 0 ] && MPIRUN+=(--allow-run-as-root)
# Under LeakSanitizer (an instrumented build): OpenMPI's own never-freed allocations are
# suppressed by library (openmpi.supp), with whole stacks so that the suppressions can see them.
# Inert in an uninstrumented build.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/openmpi.supp"

# A sweep of 4 laws x 5 payloads and a Monte Carlo of 12 draws, on one process and on two ranks.
SW=(sweep "$SCN/paper_circle.toml" --set controller.type=pd,pd_gravity,pd_feedforward,computed_torque
    --range robot.m4=0.3:2.3:5)
run "${SW[@]}" --csv "$TMP/one.csv" --json "$TMP/one.json" --threads 1
result "sweep on one process (exit $RC)" $RC
"${MPIRUN[@]}" "$BIN" "${SW[@]}" --csv "$TMP/mpi.csv" --json "$TMP/mpi.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 0 ] && cmp -s "$TMP/mpi.csv" "$TMP/one.csv" && cmp -s "$TMP/mpi.json" "$TMP/one.json" &&
  grep -q "2 MPI ranks" "$OUT"
result "mpirun -np 2 sweep: the same bytes as one process (exit $rc)" $?
# The ranks run chunks of the job list in lanes (a chunk of the four laws mixes jobs in lanes
# with jobs one at a time): the bytes whatever the width.
for lanes in 1 4; do
  "${MPIRUN[@]}" "$BIN" "${SW[@]}" --lanes $lanes --csv "$TMP/mpi$lanes.csv" --json "$TMP/mpi$lanes.json" >"$OUT" 2>"$ERR"
  rc=$?
  said="in lanes of $lanes"
  [ $lanes -eq 1 ] && said="2 MPI ranks$"
  [ $rc -eq 0 ] && cmp -s "$TMP/mpi$lanes.csv" "$TMP/one.csv" && cmp -s "$TMP/mpi$lanes.json" "$TMP/one.json" &&
    head -1 "$OUT" | grep -q "$said"
  result "mpirun -np 2 sweep --lanes $lanes: the same bytes as one process (exit $rc)" $?
done

MC="$TMP/mc_plant.toml"
printf '[controller]\ntype = "pd_gravity"\n[uncertainty]\n"plant.m4" = {truncated_normal = [0.8, 0.4, 0.05, 2.0]}\n"plant.m3" = {uniform = [0.15, 0.25]}\n' >"$MC"
run montecarlo "$MC" --runs 12 --seed 3 --threads 1 --json "$TMP/mc1.json"
result "montecarlo on one process (exit $RC)" $RC
"${MPIRUN[@]}" "$BIN" montecarlo "$MC" --runs 12 --seed 3 --json "$TMP/mpimc.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 0 ] && cmp -s "$TMP/mpimc.json" "$TMP/mc1.json"
result "mpirun -np 2 montecarlo: the same bytes as one process (exit $rc)" $?

# One rank killed (SIGKILL, as a node's loss or an OOM kill does) once rank 0's journal holds a
# few rows: mpirun ends the job; --resume completes it, on one process or on two ranks again.
# rank_pid RANK: the process of that rank among mpirun's children (its environment says its rank).
rank_pid() {
  local p
  for p in $(pgrep -P "$mpirun_pid"); do
    if tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$1"; then
      echo "$p"
      return 0
    fi
  done
  return 1
}
# A sweep of 400 payloads of one law. The killed runs go one run a chunk (--lanes 1: about 2.5 s
# on 2 ranks here), so that the kills below come while most runs are still to run whatever the
# machine's speed (in lanes of 8 the 400 runs take 0.6 s, less than mpirun may take to pass a
# signal on); the resumed runs go in lanes (the bytes are the same).
KW=(sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:400)
run "${KW[@]}" --csv "$TMP/long.csv" --json "$TMP/long.json" --threads 2
result "a longer sweep on one process (exit $RC)" $RC
rm -f "$TMP/k.csv" "$TMP/k.json" "$TMP/k.csv.partial"
"${MPIRUN[@]}" "$BIN" "${KW[@]}" --lanes 1 --csv "$TMP/k.csv" --json "$TMP/k.json" >/dev/null 2>&1 &
mpirun_pid=$!
victim=""
for _ in $(seq 1 2000); do
  victim=$(rank_pid 1) && break
  sleep 0.005
done
# Rank 0's journal: two lines of head, then a row a job.
[ -n "$victim" ] && kill_after KILL "$victim" "$TMP/k.csv.partial" 16 2
killed=$?
wait "$mpirun_pid" 2>/dev/null
rc=$?
kept=0
[ -f "$TMP/k.csv.partial" ] && kept=$(journal_rows "$TMP/k.csv.partial" 2)
[ -n "$victim" ] && [ $killed -eq 0 ] && [ $rc -ne 0 ] && [ "$kept" -ge 16 ] && [ "$kept" -lt 400 ]
result "mpirun -np 2 sweep, rank 1 killed (SIGKILL): mpirun ends (exit $rc), rank 0's journal keeps $kept rows" $?
# The journal names no output: a copy of it beside other outputs resumes as well, once on one
# process and once on two ranks.
cp "$TMP/k.csv.partial" "$TMP/m.csv.partial" 2>/dev/null
run "${KW[@]}" --threads 1 --resume "$TMP/k.csv" --csv "$TMP/k.csv" --json "$TMP/k.json"
rc_is 0 && cmp -s "$TMP/k.csv" "$TMP/long.csv" && cmp -s "$TMP/k.json" "$TMP/long.json" && absent "$TMP/k.csv.partial"
result "then --resume on one process: the bytes of one process (exit $RC)" $?
"${MPIRUN[@]}" "$BIN" "${KW[@]}" --lanes 4 --resume "$TMP/m.csv" --csv "$TMP/m.csv" --json "$TMP/m.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 0 ] && cmp -s "$TMP/m.csv" "$TMP/long.csv" && cmp -s "$TMP/m.json" "$TMP/long.json" && absent "$TMP/m.csv.partial" &&
  grep -q "resumed from" "$OUT"
result "then --resume under mpirun -np 2 --lanes 4: the bytes of one process (exit $rc)" $?

# SIGTERM to mpirun (what scancel and a time limit send): OpenMPI passes it to every rank; no
# rank starts another chunk, rank 0 writes the finished rows, marked partial, and keeps the
# journal (mpirun's own exit status is OpenMPI's: not 0); --resume completes the bytes.
rm -f "$TMP/t.csv" "$TMP/t.json" "$TMP/t.csv.partial"
"${MPIRUN[@]}" "$BIN" "${KW[@]}" --lanes 1 --csv "$TMP/t.csv" --json "$TMP/t.json" >"$OUT" 2>"$ERR" &
mpirun_pid=$!
kill_after TERM "$mpirun_pid" "$TMP/t.csv.partial" 16 2
killed=$?
wait "$mpirun_pid" 2>/dev/null
rc=$?
finished=$("$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['jobs_finished'] if d.get('complete') is False else -1)" "$TMP/t.json" 2>/dev/null)
rows=$(( $(lines "$TMP/t.csv") - 1 ))
[ $killed -eq 0 ] && [ $rc -ne 0 ] && [ -n "$finished" ] && [ "$finished" -ge 16 ] &&
  [ "$finished" -lt 400 ] && [ "$rows" -eq "$finished" ] && [ -f "$TMP/t.csv.partial" ] &&
  grep -q "cancelled" "$ERR"
result "mpirun -np 2 sweep, SIGTERM: $finished of 400 rows written, complete: false, the journal kept (exit $rc)" $?
"${MPIRUN[@]}" "$BIN" "${KW[@]}" --resume "$TMP/t.csv" --csv "$TMP/t.csv" --json "$TMP/t.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 0 ] && cmp -s "$TMP/t.csv" "$TMP/long.csv" && cmp -s "$TMP/t.json" "$TMP/long.json" && absent "$TMP/t.csv.partial"
result "then --resume under mpirun -np 2: the bytes of one process (exit $rc)" $?

# An error on rank 0 alone (a journal left behind, which only rank 0 reads): the job ends with
# the error's exit status and message, within seconds, and the journal untouched, instead of
# rank 0 waiting in MPI_Finalize for ranks that wait for its job list (it hung, found by hand).
rm -f "$TMP/h.csv"
printf 'not a journal\n' >"$TMP/h.csv.partial"
start=$SECONDS
timeout 60 "${MPIRUN[@]}" "$BIN" "${KW[@]}" --csv "$TMP/h.csv" >"$OUT" 2>"$ERR"
rc=$?
took=$((SECONDS - start))
[ $rc -eq 2 ] && [ $took -lt 30 ] && grep -q "the journal of an unfinished run" "$ERR" &&
  absent "$TMP/h.csv" && [ "$(cat "$TMP/h.csv.partial")" = "not a journal" ]
result "mpirun -np 2 sweep, an error on rank 0 only: exit 2 in ${took} s, the journal untouched (exit $rc)" $?

cli_test_finish
