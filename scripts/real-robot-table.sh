#!/usr/bin/env bash
# The "A real robot" table of docs/real-robot.md: the paper's four controllers (Table 3's gains) on the
# paper's circle, on four plants (scenarios/robot_*.toml), sampled 1 kHz control, 1 um encoders.
# Usage: real-robot-table.sh [CPMSIM]   (default build/cpmsim). Prints a Markdown table.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup real-robot-table.sh "${1:-}"
echo "| controller | plant | position RSME [mm] | max error after 0.3 s [mm] | peak force [N] | status |"
echo "| --- | --- | ---: | ---: | ---: | --- |"
for c in pd pd_gravity pd_feedforward computed_torque; do
  for case in exact_1khz payload friction payload_friction; do
    # The scenarios set no gains: each law runs with Table 3's.
    "$cli" simulate "$root/scenarios/robot_$case.toml" --set "controller.type=$c" \
      --json "$tmp/$c-$case.json" > /dev/null 2>&1 || true
    "$py" - "$tmp/$c-$case.json" "$c" "$case" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
m = j["metrics"]
names = {"exact_1khz": "(a) exact", "payload": "(b) 1.3 kg tool", "friction": "(c) friction",
         "payload_friction": "(d) both"}
print(f"| {sys.argv[2]} | {names[sys.argv[3]]} | {1e3 * m['position_rsme']:.4f} | "
      f"{1e3 * m['max_position_error_after_settle']:.4f} | {m['peak_force']:.2f} | "
      f"{j['status']['code']} |")
PY
  done
done
