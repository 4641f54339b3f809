#!/usr/bin/env bash
# End-to-end checks of export-mjcf, validate and --plant mujoco: exit codes, messages, outputs.
# Run by ctest (builds with MuJoCo only) as: bash mujoco_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup mujoco_cli_test "$@"

# ---- export-mjcf ----------------------------------------------------------------------------
run export-mjcf "$SCN/paper_circle.toml" -o "$TMP/lumped.xml"
check "export-mjcf exits 0 (rc=$RC)" rc_is 0
check "export-mjcf writes an MJCF model" has "$TMP/lumped.xml" '<mujoco model="cpm_3prrr">'
check "export-mjcf: motors limited to max_force" has "$TMP/lumped.xml" 'ctrlrange="-120 120"'
check "export-mjcf: gravity along +z" has "$TMP/lumped.xml" 'gravity="0 0 9.8100000000000005"'
run export-mjcf "$SCN/paper_circle.toml" -o "$TMP/rod.xml" --link2 rod
check "export-mjcf --link2 rod exits 0" rc_is 0
check "rod and lumped models differ" bash -c '! cmp -s "$0" "$1"' "$TMP/lumped.xml" "$TMP/rod.xml"
run export-mjcf "$SCN/paper_circle.toml" -o "$TMP/x.xml" --link2 beam
check "export-mjcf --link2 beam exits 2 (rc=$RC)" rc_is 2
check "  and names the option" has "$ERR" "--link2 beam"
check "  and writes nothing" test ! -e "$TMP/x.xml"
run export-mjcf "$SCN/paper_circle.toml" -o "$TMP/x.xml" --solref 0 1
check "export-mjcf --solref 0 1 exits 2 (rc=$RC)" rc_is 2
run export-mjcf "$SCN/paper_circle.toml" -o "$TMP/no/such/folder/x.xml"
check "export-mjcf to a missing folder exits 2 (rc=$RC)" rc_is 2
run export-mjcf "$SCN/paper_circle.toml"
check "export-mjcf without -o exits 2 (rc=$RC)" rc_is 2

# ---- validate -------------------------------------------------------------------------------
# The whole circle in Release; half a second under the sanitizers (INSTRUMENTED), whose largest
# difference between the engines is in that first half second too (2.1e-9 m either way).
WHOLE=()
[ "$INSTRUMENTED" = 1 ] && WHOLE=(--set simulation.duration=0.5)
run validate "$SCN/paper_circle.toml" --controller scenario "${WHOLE[@]}" --json "$TMP/validate.json"
check "validate exits 0 (rc=$RC)" rc_is 0
check "validate reports the inverse dynamics" has "$OUT" "Inverse dynamics"
check "validate JSON: lumped within 1e-6 N, rod visibly different, runs within the bound" \
  "$PY" - "$TMP/validate.json" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
lumped, rod = j["inverse_dynamics"]
assert lumped["link2"] == "lumped" and rod["link2"] == "rod"
assert lumped["max_abs_difference"] < 1e-6, lumped
assert rod["max_abs_difference"] > 1e-3, rod
assert j["agree"] is True
runs = j["forward"]["results"]
assert len(runs) == 1 and runs[0]["controller"] == "computed_torque"
bound = j["forward"]["predicted_loop_residual"]
assert runs[0]["mujoco_lumped"]["max_position_difference"] <= bound
assert runs[0]["mujoco_rod"]["max_position_difference"] > bound
assert len(j["sensitivity"]) >= 5
# The shape every JSON output shares: its schema, "results", an ok status without time and
# position, actuators numbered 1-3 (actuator_of_max names the entry of max_abs_per_actuator
# that holds max_abs_difference).
assert j["schema"] == "cpmsim-validate/2", j.get("schema")
for r in runs:
    for plant in ("cpmsim", "mujoco_lumped", "mujoco_rod"):
        assert r[plant]["status"] == {"code": "ok", "message": "completed"}, r[plant]["status"]
for c in j["inverse_dynamics"]:
    a = c["actuator_of_max"]
    assert a in (1, 2, 3) and c["max_abs_per_actuator"][a - 1] == c["max_abs_difference"], c
EOF
# The plant is what both engines model. A rod link 2 ([plant] link2 = "rod") is a plant cpmsim's
# model (the paper's lumped link 2) does not reproduce: judged on the rod rows, which the run
# above shows beyond the thresholds (max |dF| > 1e-3 N against 1e-6, max |dq| above the bound),
# so validate must disagree and exit 5. Half a second of the circle keeps it short.
SHORT=(--controller scenario --set simulation.duration=0.5)
printf '[plant]\ntype = "mujoco"\nlink2 = "rod"\n' >"$TMP/rod_plant.toml"
run validate "$TMP/rod_plant.toml" "${SHORT[@]}" --json "$TMP/rod_plant.json"
check "validate of a rod link 2 plant exits 5, a disagreement (rc=$RC)" rc_is 5
check "  and says DISAGREEMENT for the rod link 2" has "$OUT" "DISAGREEMENT beyond the stated tolerances (rod link 2"
check "  JSON: agree false, judged on the rod, whose rows exceed the thresholds" \
  json "$TMP/rod_plant.json" 'd["agree"] is False and d["judged_link2"] == "rod" and d["inverse_dynamics"][1]["max_abs_difference"] > 1e-6'
# [plant]'s own robot is the one both engines model: the same comparison as a scenario whose
# [robot] is that robot, and not the paper's.
printf '[plant]\nm4 = 1.3\n' >"$TMP/heavy_plant.toml"
printf '[robot]\nm4 = 1.3\n' >"$TMP/heavy_robot.toml"
run validate "$TMP/heavy_plant.toml" "${SHORT[@]}" --json "$TMP/heavy_plant.json"
check "validate of a plant with its own m4 exits 0 (rc=$RC)" rc_is 0
run validate "$TMP/heavy_robot.toml" "${SHORT[@]}" --json "$TMP/heavy_robot.json"
check "validate of the same robot as [robot] exits 0 (rc=$RC)" rc_is 0
# The oracle of the peak: inverse-dynamics of the heavy robot (its peak, |F_z| at t = 0.5 s, is a
# sample of both), 1 kg more than the paper's robot on the z slider.
run inverse-dynamics "$TMP/heavy_robot.toml" --set simulation.duration=0.5 --csv "$TMP/heavy_id.csv"
run inverse-dynamics "$SCN/paper_circle.toml" --set simulation.duration=0.5 --csv "$TMP/paper_id.csv"
check "  both model the plant's robot: the same inverse dynamics as inverse-dynamics of it" \
  "$PY" - "$TMP/heavy_plant.json" "$TMP/heavy_robot.json" "$TMP/heavy_id.csv" "$TMP/paper_id.csv" <<'EOF'
import csv, json, sys
plant, robot = (json.load(open(f)) for f in sys.argv[1:3])
peak = lambda f: max(abs(float(r[k])) for r in csv.DictReader(open(f)) for k in ("F_x", "F_y", "F_z"))
heavy, paper = peak(sys.argv[3]), peak(sys.argv[4])
for p, r in zip(plant["inverse_dynamics"], robot["inverse_dynamics"]):
    assert p["peak_force"] == r["peak_force"] and p["max_abs_difference"] == r["max_abs_difference"], (p, r)
ours = plant["inverse_dynamics"][0]["peak_force"]
assert abs(ours - heavy) <= 1e-9 * heavy, (ours, heavy)
assert heavy > paper + 9.0, (heavy, paper)  # m4 = 1.3 kg, not the paper's 0.3 kg
EOF
# Slider friction: the viscous part judged as usual, the Coulomb difference reported (not judged).
printf '[controller]\ntype = "computed_torque"\n[plant.friction]\ncoulomb = [3, 3, 4]\nviscous = [10, 10, 12]\n' >"$TMP/friction.toml"
# The first second (half of it under the sanitizers): the Coulomb difference and the viscous
# agreement are there from the start, as on the whole circle (checked once, 16 s in Release).
FIRST=(--set simulation.duration=1)
[ "$INSTRUMENTED" = 1 ] && FIRST=(--set simulation.duration=0.5)
run validate "$TMP/friction.toml" --controller scenario "${FIRST[@]}" --json "$TMP/friction.json"
check "validate with friction exits 0 (rc=$RC)" rc_is 0
check "  and reports the Coulomb difference" has "$OUT" "Coulomb friction (a report, not judged)"
check "validate JSON with friction: viscous runs within the bound, Coulomb reported" \
  "$PY" - "$TMP/friction.json" <<'EOF'
import json, math, sys
j = json.load(open(sys.argv[1]))
f = j["friction"]
assert f["mujoco_damping"] == [10, 10, 12] and f["mujoco_frictionloss"] == [3, 3, 4], f
assert f["forward_runs"] == "viscous part" and f["coulomb_judged"] is False, f
assert j["agree"] is True
r = j["forward"]["results"][0]
bound = j["forward"]["predicted_loop_residual"]
assert r["mujoco_lumped"]["max_position_difference"] <= bound, r["mujoco_lumped"]
assert 0 < r["mujoco_lumped"]["max_friction_difference"] < 1e-3, r["mujoco_lumped"]
c = r["coulomb"]
# Two forces of at most F_C + f_v |v| (|v| < 0.3 m/s here) differ by at most 2 (4 + 12 * 0.3) N.
assert math.isfinite(c["max_friction_difference"]) and c["max_friction_difference"] <= 15.2, c
assert c["max_position_difference"] > bound, c  # the two Coulomb models do differ
EOF
printf '[plant.friction]\ncoulomb = 3\nbreakaway = 4\n' >"$TMP/stribeck.toml"
run validate "$TMP/stribeck.toml" --controller scenario
check "validate with a Stribeck peak exits 2 (rc=$RC)" rc_is 2
check "  and names the key" has "$ERR" "plant.friction.breakaway[0]"

run validate "$SCN/paper_circle.toml" --controller none
check "validate --controller none exits 2 (rc=$RC)" rc_is 2

# ---- --plant mujoco ---------------------------------------------------------------------------
run simulate "$SCN/paper_circle.toml" --plant mujoco --json "$TMP/sim.json" --csv "$TMP/sim.csv"
check "simulate --plant mujoco exits 0 (rc=$RC)" rc_is 0
check "simulate --plant mujoco: JSON names the plant" \
  "$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["plant"]["type"]=="mujoco" and j["complete"] and j["schema"]=="cpmsim-simulate/2"' "$TMP/sim.json"
check "simulate --plant mujoco: 4001 samples" test "$(wc -l <"$TMP/sim.csv")" -eq 4002
run simulate "$SCN/paper_circle.toml" --link2 rod
check "simulate --link2 rod without --plant mujoco exits 2 (rc=$RC)" rc_is 2
check "  and says why" has "$ERR" "--plant mujoco"
run simulate "$SCN/paper_circle.toml" --plant gazebo
check "simulate --plant gazebo exits 2 (rc=$RC)" rc_is 2
run table3 --plant mujoco --link2 rod --json "$TMP/t3.json"
check "table3 --plant mujoco --link2 rod exits 0 (rc=$RC)" rc_is 0
check "table3 on the rod plant: four rows, JSON names the plant" \
  "$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); assert len(j["results"])==4 and j["plant"]["link2"]=="rod" and j["schema"]=="cpmsim-table3/2"' "$TMP/t3.json"

cli_test_finish
