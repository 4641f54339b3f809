#!/usr/bin/env bash
# Runs the benchmark suite (Release build, with MuJoCo) and writes BENCHMARKS.md at the top of
# the repository: machine, compiler, flags, method, medians and ratios, all from one run.
#   scripts/benchmarks.sh            5 interleaved repetitions, then the benchmarks of the targets
#                                    in 5 more processes (about 20 minutes here)
#   scripts/benchmarks.sh --quick    2 repetitions of shorter runs, for a smoke test
#   scripts/benchmarks.sh --regenerate   BENCHMARKS.md again from the raw results in out/benchmarks/
# Run it on an otherwise idle machine. BENCHMARKS.md is replaced only when every step succeeded;
# the raw results are kept in out/benchmarks/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
reps=5
min_time=0.5
regenerate=0
if [[ "${1:-}" == "--quick" ]]; then
  reps=2
  min_time=0.05
elif [[ "${1:-}" == "--regenerate" ]]; then
  regenerate=1
elif [[ $# -gt 0 ]]; then
  echo "benchmarks.sh: unknown argument '$1' (expected --quick, --regenerate or nothing)" >&2
  exit 2
fi
build="$root/build"
work="$root/out/benchmarks"
write_md() {
  "$build/bench/benchmarks_md" --json "$work/run.json" --ops "$work/ops.txt" \
    --machine "$work/machine.txt" --table3-ms "$(cat "$work/table3_ms.txt")" \
    --startup-ms "$(cat "$work/startup_ms.txt")" \
    --processes "$(ls "$work"/process_*.json | tr '\n' ',' | sed 's/,$//')" --out "$work/BENCHMARKS.md"
  mv "$work/BENCHMARKS.md" "$root/BENCHMARKS.md"
  echo "benchmarks.sh: wrote $root/BENCHMARKS.md" >&2
}
if [[ $regenerate == 1 ]]; then
  # BENCHMARKS.md again from the raw results of the last run (after a change of the writer).
  for f in run.json ops.txt machine.txt table3_ms.txt startup_ms.txt process_1.json; do
    [[ -f "$work/$f" ]] || { echo "benchmarks.sh: $work/$f missing: run without --regenerate" >&2; exit 2; }
  done
  cmake --build "$build" --target benchmarks_md
  write_md
  exit 0
fi
bash "$root/scripts/build.sh" -DCPMSIM_BUILD_BENCHMARKS=ON -DCPMSIM_WITH_MUJOCO=ON
# The raw results stay in out/benchmarks/ (Google Benchmark JSON, the operation count, the
# command times), so that BENCHMARKS.md can be traced to them.
rm -rf "$work"
mkdir -p "$work"

echo "benchmarks.sh: running build/bench/cpmsim_bench ($reps repetitions)..." >&2
"$build/bench/cpmsim_bench" --benchmark_repetitions="$reps" --benchmark_min_time="$min_time" \
  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
  --benchmark_out="$work/run.json" --benchmark_out_format=json >&2

# The benchmarks of the targets again, in separate processes (each its own address layout).
processes=""
for p in 1 2 3 4 5; do
  echo "benchmarks.sh: headline benchmarks, process $p of 5..." >&2
  "$build/bench/cpmsim_bench" --benchmark_filter='BM_Rk4Step/3/|BM_MujocoStep|BM_DynamicsEvaluation|BM_Machine' \
    --benchmark_repetitions=3 --benchmark_min_time="$min_time" \
    --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
    --benchmark_out="$work/process_$p.json" --benchmark_out_format=json > /dev/null
  processes="$processes${processes:+,}$work/process_$p.json"
done

bash "$root/scripts/count-flops.sh" "$build/bench/cpmsim_bench" cpmsim::compute_dynamics \
  > "$work/ops.txt"

# Wall time of whole commands (process start to exit), 11 runs each, timed by bash itself
# ($EPOCHREALTIME, no extra process): `cpmsim table3`, and `cpmsim --version` (the start-up).
wall_ms() {
  local t0 t1
  for _ in $(seq 11); do
    t0=$EPOCHREALTIME
    "$@" > /dev/null
    t1=$EPOCHREALTIME
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f ", (b - a) * 1000 }'
  done
}
times="$(cd "$work" && wall_ms "$build/cpmsim" table3)"
startup="$(cd "$work" && wall_ms "$build/cpmsim" --version)"
echo "$times" > "$work/table3_ms.txt"
echo "$startup" > "$work/startup_ms.txt"

pkg() { dpkg-query -W -f='${Version}' "$1" 2>/dev/null || echo "not from dpkg"; }
{
  vm=""
  grep -qw hypervisor /proc/cpuinfo && vm=" (a virtual machine: the CPU flags include 'hypervisor')"
  echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores$vm"
  echo "system: $(. /etc/os-release && echo "$PRETTY_NAME"), Linux $(uname -r)"
  echo "Debian packages: libbenchmark-dev $(pkg libbenchmark-dev), libeigen3-dev $(pkg libeigen3-dev), libmujoco-dev $(pkg libmujoco-dev)"
  echo "command: scripts/benchmarks.sh${1:+ $1} ($reps repetitions of at least $min_time s each, where a benchmark does not set its own minimum)"
} > "$work/machine.txt"

write_md
