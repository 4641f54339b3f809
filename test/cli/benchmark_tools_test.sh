#!/usr/bin/env bash
# The tools behind BENCHMARKS.md: scripts/count-flops.sh on the built CLI (its counts against the
# source's: two divisions and one square root per limb, no loop, about 210 multiplications and
# additions), bench/benchmarks_md on hand-made Google Benchmark output whose ratios and bound are
# worked out here by hand, its refusal of incomplete input (nothing written), and a smoke run of
# the benchmark binary. No timing is asserted.
# Usage: benchmark_tools_test.sh CPMSIM_CLI BENCHMARKS_MD CPMSIM_BENCH
set -euo pipefail
cli="$1"; md_tool="$2"; bench="$3"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
val() { sed -n "s/^$1 //p" "$work/ops.txt"; }

# --- count-flops.sh ---------------------------------------------------------------------------
bash "$root/scripts/count-flops.sh" "$cli" > "$work/ops.txt"
cat "$work/ops.txt"
[[ "$(val div)" == 6 ]] || fail "divisions: $(val div), expected 6 (1/r^2 and 1/(h r) per limb)"
[[ "$(val sqrt)" == 3 ]] || fail "square roots: $(val sqrt), expected 3 (one per limb)"
[[ "$(val backward_jumps)" == 0 ]] || fail "backward jumps on the main path: $(val backward_jumps)"
ma=$(( $(val mul) + $(val add) ))
(( ma >= 190 && ma <= 230 )) || fail "multiplications + additions: $ma, the source has 210"
(( $(val instructions) > ma )) || fail "instructions: $(val instructions), fewer than the arithmetic"
for f in cpmsim::inverse_kinematics cpmsim::dynamics_terms; do
  grep -q "$f" <<< "$(val functions)" || fail "$f not among the counted functions"
done
if bash "$root/scripts/count-flops.sh" "$cli" cpmsim::no_such_function > /dev/null 2> "$work/err"; then
  fail "count-flops.sh accepted an unknown function"
fi
grep -q "no function cpmsim::no_such_function" "$work/err" || fail "unclear error: $(cat "$work/err")"

# --- benchmarks_md ----------------------------------------------------------------------------
# One aggregate (median and cv) per benchmark; times in the units Google Benchmark writes.
agg() {  # name time unit items_per_second
  printf '{"name":"%s_median","run_name":"%s","run_type":"aggregate","repetitions":3,"aggregate_name":"median","real_time":%s,"cpu_time":%s,"time_unit":"%s","items_per_second":%s},\n' "$1" "$1" "$2" "$2" "$3" "$4"
  printf '{"name":"%s_cv","run_name":"%s","run_type":"aggregate","repetitions":3,"aggregate_name":"cv","real_time":0.02,"cpu_time":0.02,"time_unit":"%s"},\n' "$1" "$1" "$3"
}
{
  echo '{"context":{"date":"2026-01-01T00:00:00","num_cpus":2,"mhz_per_cpu":2000,"library_build_type":"release","cpmsim_compiler":"GNU 12","cpmsim_flags":"-O3","mujoco_version":"2.2.2"},"benchmarks":['
  agg BM_Rk4Step/3/0 100 ns 1e7
  agg BM_Rk4Step/3/1 0.2 us 5e6
  agg BM_MujocoStep 6 us 1.6667e5
  agg BM_DynamicsEvaluation 250 ns 4e6
  agg BM_MachineMul 1 ns 1e9
  agg BM_MachineAdd 1 ns 1e9
  agg BM_MachineMulAndAdd 0.5 ns 2e9
  agg BM_MachineDiv 10 ns 1e8
  agg BM_MachineSqrt 10 ns 1e8
  agg BM_Batch/1/min_time:2.000/real_time 300 ms 0
  agg BM_Batch/2/min_time:2.000/real_time 160 ms 0
  agg BM_SweepCommand/mpi:0/ways:1/runs:800/iterations:1/manual_time 16 s 0
  agg BM_SweepCommand/mpi:0/ways:2/runs:800/iterations:1/manual_time 8.5 s 0
  agg BM_SweepCommand/mpi:1/ways:1/runs:800/iterations:1/manual_time 16.5 s 0
  agg BM_SweepCommand/mpi:1/ways:2/runs:800/iterations:1/repeats:7/manual_time 10 s 0
  agg BM_SweepCommand/mpi:1/ways:1/runs:2/iterations:1/manual_time 0.5 s 0
  agg BM_SweepCommand/mpi:1/ways:2/runs:2/iterations:1/manual_time 1.5 s 0
  agg BM_Workspace/5/1 6800 ms 0
  agg BM_DesignSearch/1/real_time 480 ms 0
  agg BM_DesignSearch/2/real_time 300 ms 0
  echo '{"name":"BM_ForwardSolve","run_name":"BM_ForwardSolve","run_type":"iteration","real_time":5,"time_unit":"ns"}]}'
} > "$work/run.json"
printf 'mul 100\nadd 50\ndiv 2\nsqrt 1\nneg 4\ninstructions 400\nbackward_jumps 0\nfunctions cpmsim::compute_dynamics\n' > "$work/ops.txt"
echo "CPU: test machine" > "$work/machine.txt"
"$md_tool" --json "$work/run.json" --ops "$work/ops.txt" --machine "$work/machine.txt" \
  --table3-ms "30 20 40" --startup-ms "7.5 8 9" --out "$work/B.md"
# mj_step / step = 6000 / 100 = 60 (held: 6000 / 200 = 30). Bound: max(100 mul / 1e9 = 100 ns,
# 50 add / 1e9 = 50 ns, 150 / 2e9 = 75 ns, 2 / 1e8 + 1 / 1e8 = 30 ns) = 100 ns; 250 / 100 = 2.50.
grep -q '\*\*60x\*\* (controller at every stage); 30x' "$work/B.md" || fail "step ratio"
grep -q 'bound of 100.0 ns: \*\*2.50x\*\* | met' "$work/B.md" || fail "dynamics bound"
grep -q '153 floating-point operations' "$work/B.md" || fail "operation total"
grep -q 'The arithmetic is 153 of the 400 instructions' "$work/B.md" || fail "instruction total"
grep -q 'median 30.0 ms over 3 runs of the whole command (min 20.0, max 40.0); of it, the start-up of the process (`cpmsim --version`, median) 8.0 ms; 30% of the 100 ms | under' "$work/B.md" \
  || fail "table3 wall time"
grep -q 'CPU: test machine' "$work/B.md" || fail "machine lines"
# Names with a benchmark's own minimum time or repetitions: found under the plain name
# (300 / 160 = 1.875; the last sweep row below too).
grep -q '| batch, 1 thread / 2 threads | 1.88 |' "$work/B.md" || fail "min_time in a name"
# The design questions' benchmarks: their rows, and the second core's gain (480 / 300 = 1.60).
grep -q '^| `BM_Workspace/5/1` | the paper robot.s usable workspace at 5 mm .* | 6.80 s |' "$work/B.md" || fail "workspace row"
grep -q '^| `BM_DesignSearch/2/real_time` | the same search, 2 threads | 300.00 ms |' "$work/B.md" || fail "design row"
grep -q '| design search, 1 thread / 2 threads | 1.60 |' "$work/B.md" || fail "design ratio"
grep -q '| `BM_Batch/2/real_time` | .* | 160.00 ms |' "$work/B.md" || fail "batch row"
grep -q '| `BM_MujocoStep` | .* | 6.00 us | 2.0% |' "$work/B.md" || fail "unit conversion"
# The sweep command: 16 / 8.5 = 1.88 meets the 1.8x, 16.5 / 10 = 1.65 does not.
grep -q '`cpmsim sweep`, 2 threads against 1: .* | 16.00 s vs 8.50 s .*\*\*1.88x\*\*.* | met |' "$work/B.md" \
  || fail "sweep threads row"
grep -q '`cpmsim sweep`, 2 MPI ranks against 1: .* | 16.50 s vs 10.00 s .*\*\*1.65x\*\*.* | NOT met |' "$work/B.md" \
  || fail "sweep MPI row"
# Net of the fixed cost (2 runs): (16.5 - 0.5) / (10 - 1.5) = 1.88; none given for threads.
grep -q 'fixed cost (the same with 2 runs) 0.50 s and 1.50 s, the 798 runs beyond it 1.88x; cv' "$work/B.md" \
  || fail "sweep net of the fixed cost"
grep -q '2 threads against 1: .*\*\*1.88x\*\*; cv' "$work/B.md" || fail "sweep threads without fixed cost"
grep -q '| sweep command, 800 runs, 1 MPI rank / 2 MPI ranks | 1.65 |' "$work/B.md" || fail "sweep ratio"
grep -q '| `BM_SweepCommand/mpi:0/ways:2/runs:800/iterations:1/manual_time` | .* | 8.50 s |' "$work/B.md" \
  || fail "times of a second and more in seconds"
# A slower step breaks the 50x target, and says so.
sed 's/"real_time":100,"cpu_time":100/"real_time":150,"cpu_time":150/' "$work/run.json" > "$work/slow.json"
"$md_tool" --json "$work/slow.json" --ops "$work/ops.txt" --machine "$work/machine.txt" --out "$work/S.md"
grep -q '\*\*40x\*\* .* | NOT met |' "$work/S.md" || fail "a missed target must read NOT met"
# Separate processes: the median and range of their ratios (40x, 60x, 90x).
for us in 4 6 9; do
  sed "s/\"real_time\":6,\"cpu_time\":6,\"time_unit\":\"us\"/\"real_time\":$us,\"cpu_time\":$us,\"time_unit\":\"us\"/" \
    "$work/run.json" > "$work/p$us.json"
done
"$md_tool" --json "$work/run.json" --ops "$work/ops.txt" --machine "$work/machine.txt" \
  --processes "$work/p4.json,$work/p6.json,$work/p9.json" --out "$work/M.md"
grep -q 'over 3 separate processes: median 60x, from 40x to 90x | met' "$work/M.md" \
  || fail "median over processes"
grep -q 'run again in 3 separate processes' "$work/M.md" || fail "method names the processes"

# Incomplete input: exit 2, a message naming what is missing, no file.
grep -v 'BM_MachineSqrt' "$work/run.json" > "$work/partial.json"
if "$md_tool" --json "$work/partial.json" --ops "$work/ops.txt" --machine "$work/machine.txt" \
     --out "$work/P.md" 2> "$work/err"; then
  fail "benchmarks_md accepted a run without BM_MachineSqrt"
fi
grep -q "no median for BM_MachineSqrt" "$work/err" || fail "unclear error: $(cat "$work/err")"
[[ ! -e "$work/P.md" && ! -e "$work/P.md.tmp" ]] || fail "partial output left behind"
echo '{"context":' > "$work/broken.json"
if "$md_tool" --json "$work/broken.json" --ops "$work/ops.txt" --machine "$work/machine.txt" \
     --out "$work/P.md" 2> "$work/err"; then
  fail "benchmarks_md accepted broken JSON"
fi
grep -q "broken.json: not Google Benchmark JSON" "$work/err" || fail "unclear error: $(cat "$work/err")"

# --- the benchmark binary runs -----------------------------------------------------------------
"$bench" --benchmark_filter='BM_ForwardSolve$|BM_Rk4Step/3/0' --benchmark_min_time=0.01 \
  --benchmark_format=json > "$work/smoke.json"
grep -q '"name": "BM_Rk4Step/3/0"' "$work/smoke.json" || fail "smoke run"
echo "benchmark tools: all checks passed"
