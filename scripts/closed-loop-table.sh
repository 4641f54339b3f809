#!/usr/bin/env bash
# The "Closing the loop" table of docs/real-robot.md: the paper's four controllers (Table 3's gains) on the real
# robot of case (d) (scenarios/robot_payload_friction.toml: a 1.3 kg tool, Stribeck friction;
# sampled 1 kHz control, 1 um encoders), first with the nominal model, then with the model
# identified from a simulated experiment on that robot (scenarios/identification_experiment.toml),
# without and with friction compensation.
#   1. cpmsim simulate scenarios/identification_experiment.toml --csv run.csv
#   2. the positions rounded to the encoders' 1 um (the trace records the true positions)
#   3. cpmsim identify run.csv --zoh --scenario scenarios/robot_payload_friction.toml
#        --scenario-out identified.toml
#   4. cpmsim simulate on both scenarios, each controller
# Usage: closed-loop-table.sh [CPMSIM] [OUT_DIR]   (default build/cpmsim; OUT_DIR keeps the files).
# Prints the identified parameters against the plant's, then a Markdown table.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup closed-loop-table.sh "${1:-}" "${2:-}"
"$cli" simulate "$root/scenarios/identification_experiment.toml" --csv "$tmp/run.csv" > /dev/null
"$py" - "$tmp/run.csv" "$tmp/run_1um.csv" <<'PY'
import csv, sys
with open(sys.argv[1]) as f, open(sys.argv[2], "w", newline="") as g:
    r = csv.DictReader(f)
    cols = ["t", "x", "y", "z", "F_x", "F_y", "F_z"]
    w = csv.writer(g, lineterminator="\n")
    w.writerow(cols)
    for row in r:
        # 1 um encoders: the position rounded to the nearest micrometre.
        w.writerow([row["t"]] + [repr(round(float(row[c]) * 1e6) / 1e6) for c in "xyz"] +
                   [row[c] for c in cols[4:]])
PY
"$cli" identify "$tmp/run_1um.csv" --zoh --scenario "$root/scenarios/robot_payload_friction.toml" \
  --scenario-out "$tmp/identified.toml" --json "$tmp/identified.json" > /dev/null 2>&1
"$py" - "$tmp/identified.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
p, s = j["parameters"], j["std"]
# The plant: Tables 1-2 with a 1.3 kg tool, g = 9.81 along z (PAPER-NOTES' formulas); its
# friction F_C [3, 3, 4] N, f_v [10, 10, 12] N s/m (breakaway [4, 4, 5] N is outside the model).
m1, m2, m3, m4, L1, g = 1.892994, 0.695528, 0.2, 1.3, 0.5, 9.81
truth = {"A": (m1 + 2 * m2 + m3 + m4) / 2, "B": (m1 / 6 + m2 / 4) * L1**2,
         "C": (m1 + m2) * g * L1 / 2, "E": (m1 + 2 * m2 + m3 + m4) * g}
print("| parameter | identified | std | plant | error |")
print("| --- | ---: | ---: | ---: | ---: |")
for k, t in truth.items():
    print(f"| {k} | {p[k]:.5g} | {s[k]:.2g} | {t:.5g} | {100 * (p[k] - t) / t:+.2f}% |")
for k, t in (("viscous", [10, 10, 12]), ("coulomb", [3, 3, 4])):
    for i, axis in enumerate("xyz"):
        print(f"| {k} {axis} | {p[k][i]:.4g} | {s[k][i]:.2g} | {t[i]:g} | "
              f"{100 * (p[k][i] - t[i]) / t[i]:+.2f}% |")
PY
echo
echo "| controller | model | position RSME [mm] | max error after 0.3 s [mm] | peak force [N] | status |"
echo "| --- | --- | ---: | ---: | ---: | --- |"
for c in pd pd_gravity pd_feedforward computed_torque; do
  for model in nominal identified compensated; do
    case $model in
      nominal) args=("$root/scenarios/robot_payload_friction.toml") ;;
      identified) args=("$tmp/identified.toml" --set controller.friction_compensation=false) ;;
      compensated) args=("$tmp/identified.toml") ;;
    esac
    # Table 3's gains for each law (the scenarios set none for it).
    "$cli" simulate "${args[@]}" --set "controller.type=$c" --json "$tmp/$c-$model.json" \
      > /dev/null 2>&1 || true
    "$py" - "$tmp/$c-$model.json" "$c" "$model" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
m = j["metrics"]
names = {"nominal": "nominal", "identified": "identified A, B, C, E",
         "compensated": "identified + friction compensation"}
print(f"| {sys.argv[2]} | {names[sys.argv[3]]} | {1e3 * m['position_rsme']:.4f} | "
      f"{1e3 * m['max_position_error_after_settle']:.4f} | {m['peak_force']:.2f} | "
      f"{j['status']['code']} |")
PY
  done
done
