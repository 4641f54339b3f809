#!/usr/bin/env bash
# The retime table of docs/design-questions.md: `cpmsim retime` (200 cells, 10% headroom, the plant's robot and
# friction) on the shipped scenarios whose path it can time: the time-optimal duration T*, the
# smooth trajectory written, the scenario's own timing scaled uniformly within the same limits,
# their ratio, the actuator at its limit the longest, and the check of the written trajectory.
# Usage: retime-table.sh [CPMSIM]   (default build/cpmsim). Prints a Markdown table.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup retime-table.sh "${1:-}"
echo "| scenario | path | friction | T* [s] | written [s] | uniform scaling [s] | uniform / T* | limiting actuator (share of T*) | worst \|F\| / limit |"
echo "| --- | --- | --- | ---: | ---: | ---: | ---: | --- | ---: |"
for name in line paper_circle pick_and_place spline waypoints robot_payload_friction; do
  "$cli" retime "$root/scenarios/$name.toml" --json "$tmp/$name.json" > /dev/null
  "$py" - "$tmp/$name.json" "$name" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
a = j["limiting_actuator"]
share = j["actuator_share"][a - 1] if a else 0.0
rest = "" if j["original_at_rest"] else " (its timing does not start at rest)"
print(f"| {sys.argv[2]} | {j['scenario']['trajectory']['type']} | {'yes' if j['friction'] else 'no'} | "
      f"{j['optimal_duration']:.4f} | {j['written_duration']:.4f} | {j['uniform_duration']:.4f}{rest} | "
      f"{j['uniform_over_optimal']:.3f} | {'xyz'[a - 1] if a else 'none'} ({100 * share:.0f}%) | "
      f"{j['check']['worst_force_ratio']:.4f} |")
PY
done
