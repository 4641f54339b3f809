#!/usr/bin/env bash
# sweep and montecarlo over MPI ranks: `mpirun -np 2` writes the same bytes as one process. Added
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

MC="$TMP/mc_plant.toml"
printf '[controller]\ntype = "pd_gravity"\n[uncertainty]\n"plant.m4" = {truncated_normal = [0.8, 0.4, 0.05, 2.0]}\n"plant.m3" = {uniform = [0.15, 0.25]}\n' >"$MC"
run montecarlo "$MC" --runs 12 --seed 3 --threads 1 --json "$TMP/mc1.json"
result "montecarlo on one process (exit $RC)" $RC
"${MPIRUN[@]}" "$BIN" montecarlo "$MC" --runs 12 --seed 3 --json "$TMP/mpimc.json" >"$OUT" 2>"$ERR"
rc=$?
[ $rc -eq 0 ] && cmp -s "$TMP/mpimc.json" "$TMP/mc1.json"
result "mpirun -np 2 montecarlo: the same bytes as one process (exit $rc)" $?

cli_test_finish
