#!/usr/bin/env bash
# montecarlo and sweep in SIMD lanes (--lanes, sim/lanes.hpp) write the same bytes as one run at
# a time (--lanes 1): 40 runs of montecarlo_payload.toml (plant masses and friction drawn), 16 of
# compare_montecarlo.toml (with sensors), 12 of the sliding-mode, adaptive and ANFIS scenarios,
# and a sweep of the controller's gains and the plant's
# tool mass; widths 4 and 8 where the CPU runs
# them, on 1 and 2 threads, and a shard split. A sweep of a key that moves the step plan
# (simulation.dt) runs one at a time whatever --lanes says, with the same bytes too. A width the
# CPU cannot run, or no width at all, is refused with exit 2.
# Usage: bash lanes_cli_test.sh <path-to-cpmsim> <repo-root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup lanes_cli "$@"

# The widths this CPU runs, from /proc/cpuinfo's flags (an oracle apart from the tool's own
# dispatch): 4 with avx2, 8 with avx512f.
widths=(0)
grep -qw avx2 /proc/cpuinfo && widths+=(4)
grep -qw avx512f /proc/cpuinfo && widths+=(8)
RUNS=40
[ "$INSTRUMENTED" = 1 ] && RUNS=12

same_files() {  # same_files NAME A B
  if cmp -s "$2" "$3"; then
    ok "$1"
  else
    bad "$1"
    diff <(head -c 2000 "$2") <(head -c 2000 "$3") | head -8
  fi
}

run montecarlo "$SCN/montecarlo_payload.toml" --runs $RUNS --seed 3 --lanes 1 --threads 1 \
  --csv "$TMP/mc1.csv" --json "$TMP/mc1.json"
result "montecarlo --lanes 1 runs" $RC
check "montecarlo --lanes 1 runs one at a time" bash -c "! grep -q 'in lanes' '$OUT'"
check "montecarlo --lanes 1 wrote $RUNS rows" [ "$(lines "$TMP/mc1.csv")" -eq $((RUNS + 1)) ]
for w in "${widths[@]}"; do
  for t in 1 2; do
    run montecarlo "$SCN/montecarlo_payload.toml" --runs $RUNS --seed 3 --lanes $w --threads $t \
      --csv "$TMP/mc$w.$t.csv" --json "$TMP/mc$w.$t.json"
    result "montecarlo --lanes $w --threads $t runs" $RC
    want=$w; [ "$w" = 0 ] && want=${widths[-1]}
    if [ "$want" -gt 0 ]; then
      check "montecarlo --lanes $w --threads $t runs in lanes of $want" has "$OUT" "in lanes of $want"
    fi
    same_files "montecarlo --lanes $w --threads $t: CSV bytes of --lanes 1" \
      "$TMP/mc1.csv" "$TMP/mc$w.$t.csv"
    same_files "montecarlo --lanes $w --threads $t: JSON bytes of --lanes 1" \
      "$TMP/mc1.json" "$TMP/mc$w.$t.json"
  done
done
# The laws of Slotine and Li and ANFIS run in lanes too: 12 draws of 1 s of the shipped
# sliding-mode and adaptive scenarios and of test/anfis/circle_anfis.toml with an [uncertainty]
# of the plant's masses and friction (a copy in $TMP, beside a copy of the ANFIS model file it
# names): the summary says so, and the bytes are those of --lanes 1. A job the lanes do not take
# (a MuJoCo plant, in a build with MuJoCo): the summary says the jobs go one at a time, and why.
if [ "${#widths[@]}" -gt 1 ]; then
  cp "$ROOT/test/anfis/model.json" "$TMP/model.json"
  for law in sliding_mode adaptive anfis; do
    src="$SCN/${law}_payload.toml"
    [ "$law" = anfis ] && src="$ROOT/test/anfis/circle_anfis.toml"
    mc="$TMP/${law}_mc.toml"
    { cat "$src"
      printf '\n[uncertainty]\n"plant.m4" = {uniform = [0.8, 1.8]}\n'
      printf '"plant.friction.coulomb" = {uniform = [0, 3.5]}\n'; } > "$mc"
    SL=(--runs 12 --seed 7 --set trajectory.duration=1 --threads 1)
    run montecarlo "$mc" "${SL[@]}" --lanes 1 --csv "$TMP/$law.1.csv" --json "$TMP/$law.1.json"
    result "montecarlo of $law --lanes 1 runs" $RC
    run montecarlo "$mc" "${SL[@]}" --csv "$TMP/$law.0.csv" --json "$TMP/$law.0.json"
    result "montecarlo of $law in lanes runs" $RC
    check "montecarlo of $law runs in lanes of ${widths[-1]}" has "$OUT" "in lanes of ${widths[-1]}"
    same_files "montecarlo of $law in lanes: CSV bytes of --lanes 1" "$TMP/$law.1.csv" "$TMP/$law.0.csv"
    same_files "montecarlo of $law in lanes: JSON bytes of --lanes 1" "$TMP/$law.1.json" "$TMP/$law.0.json"
  done
  run montecarlo "$SCN/montecarlo_payload.toml" --runs 2 --set plant.type=mujoco \
    --set simulation.duration=0.2 --threads 1
  if grep -q "built without MuJoCo" "$ERR"; then
    echo "skip a MuJoCo plant runs one at a time (this cpmsim was built without MuJoCo)"
  else
    result "montecarlo of a MuJoCo plant runs" $RC
    check "its summary says one at a time, not in lanes, and why" \
      has "$OUT" "one at a time (not in lanes: plant.type = mujoco"
  fi
fi
# Shards in lanes, merged, give the unsharded run's rows.
for i in 0 1; do
  run montecarlo "$SCN/montecarlo_payload.toml" --runs $RUNS --seed 3 --shard $i/2 --csv "$TMP/sh$i.csv"
  result "montecarlo --shard $i/2 in lanes runs" $RC
done
check "the shards' rows are those of --lanes 1" \
  [ "$(tail -n +2 "$TMP/sh0.csv" "$TMP/sh1.csv" | grep -v '^==>' | grep -v '^$' | sort)" = "$(tail -n +2 "$TMP/mc1.csv" | sort)" ]

# A sweep over the law's gains (the lanes' gains differ) and the plant's tool mass.
SW=(--set "controller.kp=[8000,8000,8000],[8507,8507,8507],[9000,9000,9000]" --range plant.m4=0.3:1.3:3)
run sweep "$SCN/montecarlo_payload.toml" "${SW[@]}" --lanes 1 --csv "$TMP/sw1.csv" --json "$TMP/sw1.json"
result "sweep --lanes 1 runs" $RC
for w in "${widths[@]}"; do
  run sweep "$SCN/montecarlo_payload.toml" "${SW[@]}" --lanes $w --csv "$TMP/sw$w.csv" --json "$TMP/sw$w.json"
  result "sweep --lanes $w runs" $RC
  same_files "sweep --lanes $w: CSV bytes of --lanes 1" "$TMP/sw1.csv" "$TMP/sw$w.csv"
  same_files "sweep --lanes $w: JSON bytes of --lanes 1" "$TMP/sw1.json" "$TMP/sw$w.json"
done
# A scenario with sensors (1 kHz control, 1 um encoders, velocity by difference; computed
# torque on its own terms at the sensed state), 16 draws of 2 s: in lanes, the bytes of --lanes 1.
MCS=(--runs 16 --seed 5 --set trajectory.duration=2 --threads 1)
run montecarlo "$SCN/compare_montecarlo.toml" "${MCS[@]}" --lanes 1 --csv "$TMP/ms1.csv" --json "$TMP/ms1.json"
result "montecarlo with sensors --lanes 1 runs" $RC
for w in "${widths[@]}"; do
  [ "$w" = 0 ] && continue
  run montecarlo "$SCN/compare_montecarlo.toml" "${MCS[@]}" --lanes $w --csv "$TMP/ms$w.csv" --json "$TMP/ms$w.json"
  result "montecarlo with sensors --lanes $w runs" $RC
  check "montecarlo with sensors --lanes $w runs in lanes of $w" has "$OUT" "in lanes of $w"
  same_files "montecarlo with sensors --lanes $w: CSV bytes of --lanes 1" "$TMP/ms1.csv" "$TMP/ms$w.csv"
  same_files "montecarlo with sensors --lanes $w: JSON bytes of --lanes 1" "$TMP/ms1.json" "$TMP/ms$w.json"
done

# A key of the step plan: one run at a time, the same bytes.
run sweep "$SCN/paper_circle.toml" --set simulation.dt=1e-4,2e-4 --lanes 1 --csv "$TMP/dt1.csv"
result "sweep of simulation.dt --lanes 1 runs" $RC
run sweep "$SCN/paper_circle.toml" --set simulation.dt=1e-4,2e-4 --csv "$TMP/dt0.csv"
result "sweep of simulation.dt --lanes 0 runs" $RC
check "a sweep of simulation.dt runs one at a time" bash -c "! grep -q 'in lanes' '$OUT'"
same_files "sweep of simulation.dt: the same bytes" "$TMP/dt1.csv" "$TMP/dt0.csv"

# Refused: a width this CPU cannot run, and one that is no width.
bad_width=8
grep -qw avx512f /proc/cpuinfo && bad_width=3
run montecarlo "$SCN/montecarlo_payload.toml" --runs 2 --lanes $bad_width
check "--lanes $bad_width exits 2" rc_is 2
check "--lanes $bad_width names the option" has "$ERR" "--lanes $bad_width"
run sweep "$SCN/montecarlo_payload.toml" --set plant.m4=1,2 --lanes 2
check "--lanes 2 exits 2" rc_is 2

cli_test_finish
