#!/usr/bin/env bash
# Writes every JSON and CSV output of the CLI on the committed scenarios into OUTDIR, in the
# layout of test/golden/expected/. Wall times ("seconds...", "wall_time") are dropped from the JSON files
# (they differ run to run); CSV files are kept whole.
# Usage: bash outputs.sh <cpmsim binary> <repo root> <outdir>
set -euo pipefail
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROOT=$2
mkdir -p "$3"
OUT=$(cd "$3" && pwd)
# From the top of the tree with relative scenario paths: the JSON files name their scenario
# as given ("scenarios/line.toml"), the same in any clone.
cd "$ROOT"
SCN=scenarios
q() { "$BIN" "$@" >/dev/null; }
q table3 --json "$OUT/table3.json" --csv-dir "$OUT/table3"
for s in "$SCN"/*.toml; do
  n=$(basename "$s" .toml)
  q simulate "$s" --json "$OUT/simulate_$n.json" --csv "$OUT/simulate_$n.csv"
  q inverse-dynamics "$s" --csv "$OUT/inverse_dynamics_$n.csv"
  q feasibility "$s" --json "$OUT/feasibility_$n.json"
done
# The stability analysis of the loops of every kind: continuous, sampled with a lag and
# difference velocity, a 500 Hz hold, the adaptive and sliding-mode laws.
for n in paper_circle pick_and_place zoh_500hz adaptive_payload sliding_mode_payload; do
  q stability "$SCN/$n.toml" --json "$OUT/stability_$n.json"
done
q kinematics 0.6 0.425 0.3 --json "$OUT/kinematics.json"
q kinematics 0.5 0.4 0.35 --posture 1 1 -1 --json "$OUT/kinematics_posture.json"
q tune "$SCN/paper_circle.toml" --json "$OUT/tune.json"
q tune "$SCN/zoh_500hz.toml" --controller pd_gravity --json "$OUT/tune_zoh_pd_gravity.json"
q tune "$SCN/paper_circle.toml" --objective rsme --json "$OUT/tune_rsme.json"
q postures "$SCN/paper_circle.toml" --json "$OUT/postures.json"
q postures "$SCN/pd_circle.toml" --tune --json "$OUT/postures_tune.json"
if "$BIN" validate --help >/dev/null 2>&1 && "$BIN" simulate "$SCN/line.toml" --plant mujoco >/dev/null 2>&1; then
  q simulate "$SCN/paper_circle.toml" --plant mujoco --json "$OUT/simulate_mujoco.json" --csv "$OUT/simulate_mujoco.csv"
  q simulate "$SCN/pd_circle.toml" --plant mujoco --link2 rod --json "$OUT/simulate_mujoco_rod.json"
  q table3 --plant mujoco --json "$OUT/table3_mujoco.json"
  # The first second of the circle: every law and setting of validate at a quarter of the cost.
  q validate "$SCN/paper_circle.toml" --set simulation.duration=1 --json "$OUT/validate.json"
fi
# Wall times out of the JSON files, the rest as written (key order and number format kept).
/usr/bin/python3 - "$OUT" <<'PY'
import json, pathlib, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not (k.startswith("seconds") or k == "wall_time")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
for p in pathlib.Path(sys.argv[1]).rglob("*.json"):
    p.write_text(json.dumps(strip(json.loads(p.read_text())), indent=2) + "\n")
PY
