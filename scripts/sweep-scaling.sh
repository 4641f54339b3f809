#!/usr/bin/env bash
# Throughput of `cpmsim sweep` in one run: 1 and 2 threads, 1 and 2 MPI ranks (runs per second,
# wall time of the whole command, the 2-way ratios), alternating the four configurations over
# REPEATS rounds and keeping each one's median, so that a load on the machine hits all of them.
# Usage: sweep-scaling.sh [CPMSIM] [JOBS] [REPEATS]   (default build/cpmsim, 200, 3)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cli="${1:-$root/build/cpmsim}"
jobs="${2:-200}"
repeats="${3:-3}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mpi=(mpirun --oversubscribe -np)
[ "$(id -u)" -eq 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -np)
sweep=(sweep "$root/scenarios/paper_circle.toml" --range "robot.m4=0.3:2.3:$jobs")
declare -A times
for r in $(seq "$repeats"); do
  for config in threads1 threads2 ranks1 ranks2; do
    start=$(date +%s.%N)
    case $config in
      threads1) "$cli" "${sweep[@]}" --threads 1 --csv "$tmp/$config.csv" > /dev/null 2>&1 ;;
      threads2) "$cli" "${sweep[@]}" --threads 2 --csv "$tmp/$config.csv" > /dev/null 2>&1 ;;
      ranks1) "${mpi[@]}" 1 "$cli" "${sweep[@]}" --threads 1 --csv "$tmp/$config.csv" > /dev/null 2>&1 ;;
      ranks2) "${mpi[@]}" 2 "$cli" "${sweep[@]}" --threads 1 --csv "$tmp/$config.csv" > /dev/null 2>&1 ;;
    esac
    end=$(date +%s.%N)
    times[$config]+="$(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.3f", b - a}') "
  done
done
for c in threads2 ranks1 ranks2; do
  cmp -s "$tmp/threads1.csv" "$tmp/$c.csv" || { echo "sweep-scaling: $c wrote other bytes" >&2; exit 1; }
done
median() { tr ' ' '\n' <<< "$1" | grep . | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
t1=$(median "${times[threads1]}"); t2=$(median "${times[threads2]}")
r1=$(median "${times[ranks1]}"); r2=$(median "${times[ranks2]}")
rate() { awk -v n="$jobs" -v t="$1" 'BEGIN {printf "%.1f", n / t}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
echo "sweep of $jobs runs of the paper's circle, median wall time of $repeats rounds (the same bytes in all four)"
echo "| | wall time [s] | runs/s | 2-way / 1-way |"
echo "| --- | ---: | ---: | ---: |"
echo "| 1 thread | $t1 | $(rate "$t1") | |"
echo "| 2 threads | $t2 | $(rate "$t2") | $(ratio "$t1" "$t2") |"
echo "| 1 MPI rank | $r1 | $(rate "$r1") | |"
echo "| 2 MPI ranks | $r2 | $(rate "$r2") | $(ratio "$r1" "$r2") |"
