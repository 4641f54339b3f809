#!/usr/bin/env bash
# End-to-end checks of the cpmsim command line: exit codes (0 done, 2 bad input, 3 safety stop),
# messages and output files. Run by ctest as: bash cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup cli_test "$@"

# ---- help ----------------------------------------------------------------------------------
run --help
check "--help exits 0" rc_is 0
check "--help lists every subcommand" \
  bash -c 'for s in table3 simulate inverse-dynamics kinematics; do grep -qw -- "$s" "$0" || exit 1; done' "$OUT"
for sub in table3 simulate inverse-dynamics kinematics; do
  run "$sub" --help
  check "$sub --help exits 0" rc_is 0
  check "$sub --help prints its usage" has "$OUT" "$sub"
done

# ---- usage errors (exit 2) -------------------------------------------------------------------
run frobnicate
check "unknown subcommand exits 2 (rc=$RC)" rc_is 2
check "unknown subcommand: message on stderr" test -s "$ERR"
run
check "no subcommand exits 2 (rc=$RC)" rc_is 2
run simulate
check "simulate without a scenario exits 2 (rc=$RC)" rc_is 2
check "simulate without a scenario: stderr names the argument" has "$ERR" "scenario"
run inverse-dynamics
check "inverse-dynamics without a scenario exits 2 (rc=$RC)" rc_is 2
run kinematics 0.6 0.425
check "kinematics with two coordinates exits 2 (rc=$RC)" rc_is 2
run kinematics 0.6 0.425 abc
check "kinematics with a non-number exits 2 (rc=$RC)" rc_is 2
run simulate "$TMP/no_such.toml"
check "simulate on a missing file exits 2 (rc=$RC)" rc_is 2
check "simulate on a missing file: stderr names it" has "$ERR" "$TMP/no_such.toml"

# A mistyped option, a missing argument, a bad value: "cpmsim: error: <command>: ...", the
# closest valid option when one is a likely typo, and where the usage is; exit 2, nothing on stdout.
run simulate "$SCN/line.toml" --jsn "$TMP/typo.json"
check "mistyped option: exit 2 (rc=$RC)" rc_is 2
check "mistyped option: one line, prefixed 'cpmsim: error: simulate:'" \
  bash -c '[ "$(wc -l <"$0")" -eq 1 ] && grep -q "^cpmsim: error: simulate: " "$0"' "$ERR"
check "mistyped option: names it and the closest option" \
  has "$ERR" "unknown option '--jsn' (did you mean '--json'?)"
check "mistyped option: points at the command's --help" has "$ERR" "run 'cpmsim simulate --help'"
check "mistyped option: nothing on stdout, no file" \
  bash -c '[ ! -s "$0" ] && [ ! -e "$1" ]' "$OUT" "$TMP/typo.json"
run table3 --sample_rate 500
check "table3 --sample_rate: exit 2, suggests --sample-rate (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "(did you mean '"'"'--sample-rate'"'"'?)" "$0"' "$ERR" "$RC"
run simulate "$SCN/line.toml" --frobnicate
check "unknown option far from any: exit 2, no guess (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "unknown option '"'"'--frobnicate'"'"';" "$0" && ! grep -q "did you mean" "$0"' \
  "$ERR" "$RC"
run kinematics 0.6 0.425 abc
check "kinematics with a non-number: prefixed, CLI11's reason, the --help hint" \
  bash -c 'grep -q "^cpmsim: error: kinematics: .*abc.*; run '"'"'cpmsim kinematics --help'"'"'" "$0"' "$ERR"
run simulate
check "simulate without a scenario: prefixed 'cpmsim: error: simulate:'" \
  has "$ERR" "cpmsim: error: simulate: scenario is required"
run simulat "$SCN/line.toml"
check "mistyped command: exit 2, suggests simulate (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "unknown command '"'"'simulat'"'"' (did you mean '"'"'simulate'"'"'?)" "$0"' \
  "$ERR" "$RC"

# ---- simulate on bad scenarios: exit 2, file:line:col and key on stderr, no outputs ----------
printf '# robot with a negative link\n[robot]\nL1 = -0.5\n' >"$TMP/bad_value.toml"
run simulate "$TMP/bad_value.toml" --json "$TMP/bad_value.json" --csv "$TMP/bad_value.csv"
check "bad value: exit 2 (rc=$RC)" rc_is 2
check "bad value: stderr names file:line:col" has "$ERR" "bad_value.toml:3:6:"
check "bad value: stderr names the key and value" has "$ERR" "robot.L1 = -0.5"
check "bad value: no JSON written" absent "$TMP/bad_value.json"
check "bad value: no CSV written" absent "$TMP/bad_value.csv"

printf '[simulation]\ndt = 1e-4\nstep = 5\n' >"$TMP/bad_key.toml"
run simulate "$TMP/bad_key.toml" --json "$TMP/bad_key.json" --csv "$TMP/bad_key.csv"
check "unknown key: exit 2 (rc=$RC)" rc_is 2
check "unknown key: stderr names file:line and key" has "$ERR" "bad_key.toml:3:1: unknown key 'simulation.step'"
check "unknown key: no JSON written" absent "$TMP/bad_key.json"
check "unknown key: no CSV written" absent "$TMP/bad_key.csv"

printf '[trajectory]\nradius = 1.0\n' >"$TMP/bad_circle.toml"
run simulate "$TMP/bad_circle.toml" --json "$TMP/bad_circle.json" --csv "$TMP/bad_circle.csv"
check "circle outside the workspace: exit 2 (rc=$RC)" rc_is 2
check "circle outside the workspace: stderr names file, trajectory, time" \
  bash -c 'grep -qF "bad_circle.toml:1:1:" "$0" && grep -qF "trajectory" "$0" && grep -qF "t = 0" "$0"' "$ERR"
check "circle outside the workspace: no outputs" bash -c '[ ! -e "$0" ] && [ ! -e "$1" ]' \
  "$TMP/bad_circle.json" "$TMP/bad_circle.csv"

# The message points at the key the file sets that is at fault (file:line:col), not at the
# start of the file nor at the key the validation happened to check.
printf '# a line below a robot table\n[robot]\nL1 = 0.5\n\n[trajectory]\ntype = "line"\nstart = [0.6, 0.425, 0.3]\nduration = 1.0\n' \
  >"$TMP/no_end.toml"
run simulate "$TMP/no_end.toml"
check "missing trajectory.end: exit 2, at the [trajectory] header (5:1), not 1:1 (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "no_end.toml:5:1: trajectory.end is required" "$0"' "$ERR" "$RC"
# L1 = 500 (mm for m): 500 / 0.9144 = 546.8 times D where the paper's robot has 0.5468.
printf '[robot]\nL1 = 500\n' >"$TMP/mm.toml"
run simulate "$TMP/mm.toml" --json "$TMP/mm.json"
check "L1 = 500: exit 2, names robot.L1 at 2:6 with its value (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "mm.toml:2:6: robot.L1 = 500 m is out of scale" "$0"' "$ERR" "$RC"
check "L1 = 500: says L1 = 0.5 m is the paper's proportion, no JSON" \
  bash -c 'grep -qF "with L1 = 0.5 m" "$0" && [ ! -e "$1" ]' "$ERR" "$TMP/mm.json"
# sample_rate = 0.001 Hz: a period of 1000 s, longer than the 4 s circle.
printf '[simulation]\ndt = 1e-4\nsample_rate = 0.001\n' >"$TMP/rate.toml"
run simulate "$TMP/rate.toml"
check "sample_rate = 0.001: exit 2, names simulation.sample_rate at 3:15 (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "rate.toml:3:15: simulation.sample_rate = 0.001 Hz" "$0"' "$ERR" "$RC"
check "sample_rate = 0.001: not blamed on trajectory.duration" \
  bash -c '! grep -qF "trajectory.duration = 4" "$0"' "$ERR"

# ---- simulate the paper's scenario ---------------------------------------------------------
run simulate "$SCN/paper_circle.toml" --json "$TMP/paper.json" --csv "$TMP/paper.csv"
check "paper_circle: exit 0 (rc=$RC)" rc_is 0
check "paper_circle: JSON has scenario, status ok and the metrics" "$PY" - "$TMP/paper.json" <<'EOF'
import json, math, sys
d = json.load(open(sys.argv[1]))
for k in ("scenario", "status", "metrics"):
    assert k in d, k
assert d["status"]["code"] == "ok", d["status"]
m = d["metrics"]
for k in ("position_rsme", "velocity_rsme", "max_position_error_after_settle", "peak_force",
          "saturated_fraction"):
    assert k in m and isinstance(m[k], (int, float)) and math.isfinite(m[k]), k
# Section 5.3: every actuator force is limited to 120 N.
assert 0 < m["peak_force"] <= 120.0 + 1e-9, m["peak_force"]
assert 0.0 <= m["saturated_fraction"] <= 1.0
# Table 3 and eq. 50: computed torque tracks the circle to well under a millimetre.
assert 0 < m["position_rsme"] < 1e-3, m["position_rsme"]
sc = d["scenario"]
assert sc["controller"]["type"] == "computed_torque"
assert sc["trajectory"]["type"] == "circle"
assert sc["robot"]["L1"] == 0.5 and sc["robot"]["L2"] == 0.373
EOF
check "paper_circle: CSV header starts with t" bash -c 'head -n 1 "$0" | grep -q "^t,"' "$TMP/paper.csv"
check "paper_circle: CSV has 4001 data rows ($(($(lines "$TMP/paper.csv") - 1)))" \
  test "$(lines "$TMP/paper.csv")" -eq 4002
check "paper_circle: every CSV row has the header's field count" \
  bash -c 'awk -F, "NR==1{n=NF} NF!=n{exit 1}" "$0"' "$TMP/paper.csv"
check "paper_circle: CSV runs from t = 0 to t = 4" \
  bash -c 'awk -F, "NR==2{a=\$1} END{b=\$1} END{exit !(a==0 && b>3.9999 && b<4.0001)}" "$0"' "$TMP/paper.csv"

for f in pd_circle line waypoints zoh_500hz; do
  run simulate "$SCN/$f.toml"
  check "scenarios/$f.toml: exit 0 (rc=$RC)" rc_is 0
done

# ---- a safety stop: exit 3 -----------------------------------------------------------------
# PD with Kp = Kd = 1 cannot hold the platform against gravity (+z): starting at rest at a
# reachable point away from q_d(0), it falls along +z until limb 1 (|(y - L, z)| <= L1 + L2)
# becomes singular or leaves the workspace, long before the 4 s are over.
cat >"$TMP/drift.toml" <<'EOF'
[controller]
type = "pd"
kp = 1.0
kd = 1.0
[simulation]
initial_position = [0.5, 0.5, 0.4]
EOF
run simulate "$TMP/drift.toml" --json "$TMP/drift.json" --csv "$TMP/drift.csv"
check "safety stop: exit 3 (rc=$RC)" rc_is 3
check "safety stop: stderr says it stopped" has "$ERR" "stopped"
check "safety stop: JSON status is a stop, before the end, past z = 0.4" "$PY" - "$TMP/drift.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
s = d["status"]
assert s["code"] in ("singular", "left_workspace", "non_finite"), s
assert 0 < s["time"] < 4.0, s
assert s["position"][2] > 0.4, s   # drifted along +z, the direction of gravity
assert d["complete"] is False
EOF
check "safety stop: CSV shorter than a full run" test "$(lines "$TMP/drift.csv")" -lt 4002

# ---- kinematics ----------------------------------------------------------------------------
run kinematics 0.6 0.425 0.3
check "kinematics at P1: exit 0 (rc=$RC)" rc_is 0
# PAPER-NOTES: th_11 = 1.5605, th_21 = 0.3345, th_31 = 0.0505 rad at P1, posture (+1, -1, -1).
check "kinematics at P1: th_i1 = 1.5605, 0.3345, 0.0505" bash -c '
  got=$(awk "\$1 ~ /^[123]\$/ && NF >= 3 {printf \"%.4f \", \$2}" "$0")
  [ "$got" = "1.5605 0.3345 0.0505 " ] || { echo "       got: $got"; exit 1; }' "$OUT"
run kinematics 0.6 0.425 0.3 --json "$TMP/kin.json"
check "kinematics --json: theta1 = 1.5605, 0.3345, 0.0505" "$PY" - "$TMP/kin.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
got = [round(l["theta1"], 4) for l in d["limbs"]]
assert got == [1.5605, 0.3345, 0.0505], got
EOF
run kinematics 5 5 5
check "kinematics at (5, 5, 5): exit 2 (rc=$RC)" rc_is 2
check "kinematics at (5, 5, 5): says outside the workspace" has "$ERR" "outside the workspace"
run kinematics 0.6 0.425 0.3 --posture 1 0 -1
check "kinematics with posture entry 0: exit 2 (rc=$RC)" rc_is 2

# ---- inverse dynamics ----------------------------------------------------------------------
run inverse-dynamics "$SCN/paper_circle.toml" --csv "$TMP/id.csv"
check "inverse-dynamics: exit 0 (rc=$RC)" rc_is 0
check "inverse-dynamics: CSV header" \
  test "$(head -n 1 "$TMP/id.csv")" = "t,F_x,F_y,F_z,M_xx,M_yy,M_zz,K_x,K_y,K_z,F_fric_x,F_fric_y,F_fric_z"
check "inverse-dynamics: 4001 rows ($(($(lines "$TMP/id.csv") - 1)))" test "$(lines "$TMP/id.csv")" -eq 4002
check "inverse-dynamics: 13 fields per row" bash -c 'awk -F, "NF!=13{exit 1}" "$0"' "$TMP/id.csv"
# Of the plant (default) or of the model: the friction of [plant.friction] in F, and said so.
run inverse-dynamics "$SCN/robot_friction.toml" --csv "$TMP/id_plant.csv"
check "inverse-dynamics of the plant: says so, friction included" has "$OUT" "of the plant's robot, friction included"
run inverse-dynamics "$SCN/robot_friction.toml" --robot model --csv "$TMP/id_model.csv"
check "inverse-dynamics --robot model: says so, without friction" has "$OUT" "of the controller's model, without friction"
check "inverse-dynamics: plant F = model F + F_fric" "$PY" -c '
import csv, sys
p = list(csv.DictReader(open(sys.argv[1]))); m = list(csv.DictReader(open(sys.argv[2])))
assert len(p) == len(m) > 100
assert any(float(r["F_fric_x"]) != 0 for r in p) and all(float(r["F_fric_x"]) == 0 for r in m)
for a, b in zip(p, m):
    for c in "xyz":
        assert abs(float(a["F_" + c]) - float(b["F_" + c]) - float(a["F_fric_" + c])) < 1e-9, (a, b)
' "$TMP/id_plant.csv" "$TMP/id_model.csv"
run inverse-dynamics "$SCN/robot_friction.toml" --robot real
check "inverse-dynamics --robot real: exit 2 naming it" bash -c '[ "$0" -eq 2 ] && grep -q -- "--robot real" "$1"' "$RC" "$ERR"
run inverse-dynamics "$TMP/bad_value.toml" --csv "$TMP/id_bad.csv"
check "inverse-dynamics on a bad scenario: exit 2, no CSV (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/id_bad.csv" "$RC"

# ---- outputs into a missing folder: exit 2, nothing left -----------------------------------
run simulate "$SCN/paper_circle.toml" --json "$TMP/missing/out.json"
check "simulate --json into a missing folder: exit 2 (rc=$RC)" rc_is 2
check "simulate --json into a missing folder: stderr names the path" has "$ERR" "$TMP/missing/out.json"
check "simulate --json into a missing folder: nothing left" absent "$TMP/missing"
run simulate "$SCN/paper_circle.toml" --csv "$TMP/missing/out.csv"
check "simulate --csv into a missing folder: exit 2, nothing left (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/missing" "$RC"
run kinematics 0.6 0.425 0.3 --json "$TMP/missing/kin.json"
check "kinematics --json into a missing folder: exit 2, nothing left (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/missing" "$RC"
run table3 --json "$TMP/missing/t3.json"
check "table3 --json into a missing folder: exit 2, nothing left (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/missing" "$RC"
check "no temporary files left in the work folder" \
  bash -c '[ -z "$(find "$0" -maxdepth 1 -name "*.tmp*" -print -quit)" ]' "$TMP"

# ---- table3 --------------------------------------------------------------------------------
run table3 --json "$TMP/t3.json" --csv-dir "$TMP/t3"
check "table3: exit 0 (rc=$RC)" rc_is 0
check "table3: JSON results with the paper's Table 3 and our metrics" "$PY" - "$TMP/t3.json" <<'EOF'
import json, math, sys
d = json.load(open(sys.argv[1]))
rows = d["results"]
# Table 3 (PAPER-NOTES): controller, Kp, Kd, position RSME, velocity RSME.
paper = [("pd", 12691, 436, 0.0027, 0.0223),
         ("pd_gravity", 8507, 436, 3.4804e-4, 0.021),
         ("pd_feedforward", 7053, 436, 3.0256e-4, 0.0182),
         ("computed_torque", 2550.25, 101, 2.3469e-4, 0.0161)]
assert len(rows) == 4, len(rows)
keys = ("controller", "kp", "kd", "position_rsme", "velocity_rsme",
        "max_position_error_after_settle", "peak_force", "saturated_fraction",
        "paper_position_rsme", "paper_velocity_rsme")
for row, (name, kp, kd, prsme, vrsme) in zip(rows, paper):
    for k in keys:
        assert k in row, (name, k)
    assert row["controller"] == name, (row["controller"], name)
    assert row["kp"] == [kp] * 3 and row["kd"] == [kd] * 3, (name, row["kp"], row["kd"])
    assert math.isclose(row["paper_position_rsme"], prsme, rel_tol=1e-12), name
    assert math.isclose(row["paper_velocity_rsme"], vrsme, rel_tol=1e-12), name
    for k in ("position_rsme", "velocity_rsme", "max_position_error_after_settle"):
        assert math.isfinite(row[k]) and row[k] > 0, (name, k, row[k])
    assert 0 < row["peak_force"] <= 120.0 + 1e-9, (name, row["peak_force"])
    assert 0.0 <= row["saturated_fraction"] <= 1.0
# The paper's ranking of position RSMEs: PD worst, computed torque best.
p = [r["position_rsme"] for r in rows]
assert p[0] > p[1] > p[2] > p[3], p
EOF
for c in pd pd_gravity pd_feedforward computed_torque; do
  check "table3: $c.csv has a header and 4001 rows" \
    bash -c '[ -f "$0" ] && head -n 1 "$0" | grep -q "^t," && [ "$(wc -l <"$0")" -eq 4002 ]' "$TMP/t3/$c.csv"
done
check "table3: exactly four CSVs" test "$(find "$TMP/t3" -name '*.csv' | wc -l)" -eq 4

# ---- one shape for every JSON output; CSV without -0 ------------------------------------------
# Every JSON output names its form in "schema" ("cpmsim-<command>/<version>"), a list of runs is
# "results", a complete run's status carries no time or position, and limbs and actuators are
# numbered 1-3 as in the paper. The study commands' outputs here are small runs of each.
cat >"$TMP/feas_line.toml" <<'EOF'
# Zero gravity: F = M q_ddot + G q_dot scales by s^2, so the actuator with the largest peak
# limits the speed-up. Along y at x = 0.68, limb 3 (reach |(x, D - L - y)|) is the most stretched.
[robot]
gravity = [0.0, 0.0, 0.0]
[trajectory]
type = "line"
start = [0.68, 0.3, 0.35]
end = [0.68, 0.55, 0.35]
duration = 1.0
EOF
# PD with Kp = Kd = 1 lets gravity (+z) pull the platform up from (0.6, 0.3, 0.4): limb 2's
# reach |(z, x - L)| grows fastest (x - L > y - L), so limb 2, as the paper numbers it, turns
# singular first; the wide margin (0.2) makes it a singular stop rather than a workspace exit.
cat >"$TMP/singular_limb2.toml" <<'EOF'
[controller]
type = "pd"
kp = 1.0
kd = 1.0
[simulation]
initial_position = [0.6, 0.3, 0.4]
singularity_margin = 0.2
EOF
shape_ok=1
run tune "$SCN/paper_circle.toml" --controller pd_gravity --json "$TMP/shape_tune.json"
[ "$RC" -eq 0 ] || shape_ok=0
run postures "$SCN/paper_circle.toml" --json "$TMP/shape_postures.json"
[ "$RC" -eq 0 ] || shape_ok=0
run feasibility "$TMP/feas_line.toml" --json "$TMP/shape_feas.json"
[ "$RC" -eq 0 ] || shape_ok=0
check "shape: tune, postures and feasibility run (exit 0)" test "$shape_ok" -eq 1
run simulate "$TMP/singular_limb2.toml" --json "$TMP/shape_singular.json"
check "shape: the drift towards limb 2's singularity is a safety stop (rc=$RC)" rc_is 3
check "shape: schema on every JSON output, one list name, no fake position, paper's limb numbers" \
  "$PY" - "$TMP" <<'EOF'
import json, math, os, sys
tmp = sys.argv[1]
def load(name):
    return json.load(open(os.path.join(tmp, name)))
outputs = {"t3.json": "table3", "paper.json": "simulate", "kin.json": "kinematics",
           "drift.json": "simulate", "shape_tune.json": "tune", "shape_postures.json": "postures",
           "shape_feas.json": "feasibility", "shape_singular.json": "simulate"}
# Version 2 gave each key one shape (docs/outputs.md); kinematics kept its first form.
versions = {"table3": 2, "simulate": 2, "kinematics": 1, "tune": 2, "postures": 2, "feasibility": 2}
for name, form in outputs.items():
    d = load(name)
    assert d.get("schema") == f"cpmsim-{form}/{versions[form]}", (name, d.get("schema"))
    assert "rows" not in d, name

# One name for the list of runs.
for name, n in (("t3.json", 4), ("shape_tune.json", 1), ("shape_postures.json", 8)):
    assert len(load(name)["results"]) == n, name

# A complete run's status: code and message, no time, position or limb (they were 0, [0,0,0]).
def statuses():
    yield "paper.json", load("paper.json")["status"]
    for name in ("t3.json", "shape_tune.json", "shape_postures.json"):
        for r in load(name)["results"]:
            yield name, r["status"]
n_ok = 0
for name, s in statuses():
    if s["code"] == "ok":
        assert s == {"code": "ok", "message": "completed"}, (name, s)
        n_ok += 1
assert n_ok >= 4 + 1 + 1 + 1, n_ok   # table3's four, simulate, tune, at least one posture

# A stop keeps its time and position.
s = load("drift.json")["status"]
assert s["code"] != "ok" and s["time"] > 0 and len(s["position"]) == 3, s

# Limbs: the paper's numbers. Oracle, independent of the library's closed form: the reach r of
# limb i in its plane (limb 1: (y - L, z); limb 2: (z, x - L); limb 3: (x, D - L - y)) gives
# cos(th_i1 - th_i2) = (r^2 - L1^2 - L2^2) / (2 L1 L2), hence |sin(th_i1 - th_i2)|.
def measures(robot, p):
    L, L1, L2, D = robot["L"], robot["L1"], robot["L2"], robot["D"]
    x, y, z = p
    out = []
    for u, v in ((y - L, z), (z, x - L), (x, D - L - y)):
        c = (u * u + v * v - L1 * L1 - L2 * L2) / (2 * L1 * L2)
        out.append(math.sqrt(max(0.0, 1 - c * c)))
    return out

d = load("shape_singular.json")
s = d["status"]
m = measures(d["scenario"]["robot"], s["position"])
assert s["code"] == "singular", s
assert s["limb"] == 2 and min(range(3), key=lambda i: m[i]) + 1 == 2, (s, m)
assert m[1] <= 0.2 + 1e-9 and m[1] > 0.19 and min(m[0], m[2]) > 0.3, m
assert f"limb {s['limb']} is singular" in s["message"], s["message"]

k = load("kin.json")
assert [l["limb"] for l in k["limbs"]] == [1, 2, 3], k["limbs"]
for l, want in zip(k["limbs"], measures({"L": 0.105, "L1": 0.5, "L2": 0.373, "D": 0.9144},
                                         k["position"])):
    assert abs(l["singularity_measure"] - want) < 1e-9, (l, want)

f = load("shape_feas.json")
m = measures(f["scenario"]["robot"], f["min_singularity_point"])
assert f["min_singularity_limb"] == 3 == min(range(3), key=lambda i: m[i]) + 1, (f, m)
assert abs(f["min_singularity_measure"] - m[2]) < 1e-9, (f["min_singularity_measure"], m)
peak = f["peak_force_per_actuator"]
assert f["limiting_actuator"] == 2 == max(range(3), key=lambda i: peak[i]) + 1, (f, peak)
EOF

# CSV: -0 is written 0. The paper's circle starts with vx_d = -r w sin(0) = -0 (and e_dot_x = -0).
run inverse-dynamics "$TMP/feas_line.toml" --csv "$TMP/shape_id.csv"
run simulate "$SCN/line.toml" --csv "$TMP/shape_line.csv"
check "CSV: no -0 in the traces and inverse dynamics" bash -c '
  for f in "$@"; do ! grep -qE -- "(^|,)-0(\.0*)?(,|$)" "$f" || { echo "       -0 in $f"; exit 1; }; done' \
  _ "$TMP/paper.csv" "$TMP/shape_line.csv" "$TMP/shape_id.csv" "$TMP"/t3/*.csv
check "CSV: the paper's circle at t = 0 has vx_d and edot_x written 0" "$PY" - "$TMP/paper.csv" <<'EOF'
import csv, sys
row = next(csv.DictReader(open(sys.argv[1])))
assert row["t"] == "0" and row["vx_d"] == "0" and row["edot_x"] == "0", row
assert float(row["vy_d"]) > 0.27, row   # r w = 0.175 pi / 2
EOF

# ---- provenance: tool_version and command in every JSON output and report ---------------------
# The version is project()'s in CMakeLists.txt (read here, not from the binary); the command is
# the command line without the outputs' paths and the execution-only options, quoted for the
# shell: run again (with an output added), it writes the same bytes.
VERSION=$(sed -n 's/^project(cpmsim VERSION \([0-9.]*\).*/\1/p' "$ROOT/CMakeLists.txt")
run --version
check "--version prints project()'s version ($VERSION)" test "$(cat "$OUT")" = "cpmsim $VERSION"
check "provenance: every JSON output above has tool_version $VERSION and its command" \
  "$PY" - "$TMP" "$VERSION" <<'EOF'
import json, os, sys
tmp, version = sys.argv[1], sys.argv[2]
for name, form in (("t3.json", "table3"), ("paper.json", "simulate"), ("kin.json", "kinematics"),
                   ("shape_tune.json", "tune"), ("shape_postures.json", "postures"),
                   ("shape_feas.json", "feasibility"), ("shape_singular.json", "simulate")):
    d = json.load(open(os.path.join(tmp, name)))
    assert d["tool_version"] == version, (name, d["tool_version"])
    c = d["command"]
    assert c.startswith(f"cpmsim {form}"), (name, c)
    assert "--json" not in c and "--csv" not in c and name not in c, (name, c)
EOF
mkdir -p "$TMP/a dir"
cp "$SCN/line.toml" "$TMP/a dir/it's.toml"
run simulate "$TMP/a dir/it's.toml" --set simulation.duration=0.3 --set 'controller.type=pd' \
  --json "$TMP/prov1.json" --csv="$TMP/prov1.csv" --report "$TMP/prov1.html"
check "provenance: simulate with a quoted path exits 0 (rc=$RC)" rc_is 0
CMD=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['command'])" "$TMP/prov1.json")
check "provenance: the command names the scenario and the overrides, not the outputs" \
  test "$CMD" = "cpmsim simulate '$TMP/a dir/it'\''s.toml' --set simulation.duration=0.3 --set controller.type=pd"
(cd "$TMP" && eval "'$BIN'${CMD#cpmsim} --json '$TMP/prov2.json'") >/dev/null 2>&1
check "provenance: the recorded command, run again, writes the same JSON" cmp -s "$TMP/prov1.json" "$TMP/prov2.json"
check "provenance: the report carries the version and the command" \
  "$PY" - "$TMP/prov1.html" "$VERSION" "$CMD" <<'EOF'
import json, re, sys
html = open(sys.argv[1]).read()
assert f'<meta name="generator" content="cpmsim {sys.argv[2]}">' in html
m = re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', html, re.S)
d = json.loads(m.group(1))
assert d["tool_version"] == sys.argv[2] and d["command"] == sys.argv[3], (d["tool_version"], d["command"])
EOF

# ---- sizing and pick-and-place figures (docs/sizing.md) --------------------------------------
# A bad settle_band: exit 2, file:line:col, the key, the value and what is expected.
printf '[simulation]\nsettle_band = -1e-4\n' >"$TMP/band.toml"
run simulate "$TMP/band.toml" --json "$TMP/band.json"
check "settle_band = -1e-4: exit 2, names simulation.settle_band at 2:15 and > 0 (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "band.toml:2:15: simulation.settle_band" "$0" && grep -qF "> 0" "$0" && [ ! -e "$2" ]' \
  "$ERR" "$RC" "$TMP/band.json"
run simulate "$SCN/line.toml" --set simulation.settle_band=0
check "--set simulation.settle_band=0: exit 2, names the key (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "simulation.settle_band" "$0"' "$ERR" "$RC"
# The waypoints of the pick-and-place cycle: one move a segment, the sizing figures per
# actuator, in the JSON, the two CSVs and stdout; the JSON's figures recomputed from the trace.
# The band is 0.5 mm: the controller does not know the 2 kg tool, which sags 0.49 mm at rest.
run simulate "$SCN/pick_and_place.toml" --json "$TMP/pp.json" --csv "$TMP/pp.csv" \
  --sizing-csv "$TMP/pp_sizing.csv" --moves-csv "$TMP/pp_moves.csv" --set simulation.settle_band=5e-4
check "pick_and_place: exit 0 (rc=$RC)" rc_is 0
check "pick_and_place: stdout has the actuators' and the moves' tables and the cycle time" \
  bash -c 'grep -q "^  actuators " "$0" && grep -q "^  moves " "$0" && grep -q "^  cycle time " "$0" && grep -qF "peak |F| (max over actuators)" "$0"' "$OUT"
check "pick_and_place: JSON sizing and moves agree with the trace CSV" "$PY" - "$TMP/pp.json" "$TMP/pp.csv" "$TMP/pp_sizing.csv" "$TMP/pp_moves.csv" <<'EOF'
import csv, json, math, sys
d = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
t = [float(r["t"]) for r in rows]
rel = lambda a, b: abs(a - b) <= 1e-9 * max(abs(b), 1e-300)
names = ["peak_force", "rms_force", "peak_requested_force", "rms_requested_force", "peak_speed",
         "peak_power", "positive_work", "net_work", "positive_work_per_period", "net_work_per_period"]
acts = d["metrics"]["actuators"]
assert sorted(acts) == ["x", "y", "z"], acts
for a in "xyz":
    A = acts[a]
    assert sorted(A) == sorted(names), A
    F = [float(r["F_" + a]) for r in rows]
    R = [float(r["F_req_" + a]) for r in rows]
    v = [float(r["v" + a]) for r in rows]
    p = [f * s for f, s in zip(F, v)]
    n = len(rows)
    want = {"peak_force": max(map(abs, F)), "rms_force": math.sqrt(sum(f * f for f in F) / n),
            "peak_requested_force": max(map(abs, R)), "rms_requested_force": math.sqrt(sum(f * f for f in R) / n),
            "peak_speed": max(map(abs, v)), "peak_power": max(map(abs, p)),
            "net_work": sum((t[k] - t[k - 1]) * (p[k] + p[k - 1]) / 2 for k in range(1, n)),
            "positive_work": sum((t[k] - t[k - 1]) * (max(p[k], 0) + max(p[k - 1], 0)) / 2 for k in range(1, n))}
    for k, w in want.items():
        # The CSV holds the trace to round-trip precision: the same numbers.
        assert rel(A[k], w), (a, k, A[k], w)
    assert A["positive_work_per_period"] is None and A["net_work_per_period"] is None, A
assert d["metrics"]["period"] is None and d["metrics"]["periods"] == 0
# The norm figure keeps its name: the max over the actuators.
assert d["metrics"]["peak_force"] == max(acts[a]["peak_force"] for a in "xyz")
moves = d["moves"]
assert [m["move"] for m in moves] == [1, 2, 3, 4], moves
band = d["scenario"]["simulation"]["settle_band"]
assert band == 5e-4, band
e = [math.sqrt(sum(float(r["e_" + a]) ** 2 for a in "xyz")) for r in rows]
arrivals = [0.35, 0.65, 1.0, 1.25]
for j, m in enumerate(moves):
    assert abs(m["arrival"] - arrivals[j]) < 1e-12, m
    k = min(range(len(t)), key=lambda i: abs(t[i] - arrivals[j]))
    assert abs(t[k] - arrivals[j]) < 1e-9
    assert rel(m["arrival_error"], e[k]), (m, e[k])
    end = arrivals[j] if j + 1 < 4 else t[-1]  # back to back: the next move departs on arrival
    window = [i for i in range(len(t)) if arrivals[j] - 1e-9 <= t[i] <= end + 1e-9]
    assert rel(m["max_error_at_rest"], max(e[i] for i in window)), m
    out = [i for i in window if e[i] > band]
    if not out:
        assert m["settling_time"] == 0 and m["settled"], m
    elif out[-1] == window[-1]:
        assert m["settling_time"] is None and not m["settled"], m
    else:
        assert abs(m["settling_time"] - (t[out[-1] + 1] - arrivals[j])) < 1e-9, m
last = moves[-1]
assert last["settling_time"] is not None, last
assert abs(d["cycle_time"] - (1.25 + last["settling_time"])) < 1e-12, d["cycle_time"]
# The two CSVs: their headers, one line per actuator and per move, the JSON's numbers.
sz = list(csv.DictReader(open(sys.argv[3])))
assert [r["actuator"] for r in sz] == ["x", "y", "z"], sz
assert list(sz[0]) == ["actuator"] + names, list(sz[0])
for r in sz:
    assert float(r["rms_force"]) == acts[r["actuator"]]["rms_force"], r
    assert r["net_work_per_period"] == "", r
mv = list(csv.DictReader(open(sys.argv[4])))
assert list(mv[0]) == ["move", "departure", "arrival", "rest_end", "arrival_error", "settling_time",
                       "max_error_moving", "max_error_at_rest"], list(mv[0])
assert len(mv) == 4 and mv[3]["rest_end"] == "", mv
for r, m in zip(mv, moves):
    assert float(r["arrival_error"]) == m["arrival_error"], (r, m)
EOF
# The paper's circle: no moves; one whole period of 4 s, whose works are the run's.
run simulate "$SCN/paper_circle.toml" --json "$TMP/pc.json" --moves-csv "$TMP/pc_moves.csv"
check "paper_circle: no moves, one period, per-period works of the run (rc=$RC)" "$PY" - "$TMP/pc.json" "$TMP/pc_moves.csv" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["moves"] == [] and d["cycle_time"] is None, (d["moves"], d["cycle_time"])
m = d["metrics"]
assert abs(m["period"] - 4.0) < 1e-12 and m["periods"] == 1, m
for a in "xyz":
    A = m["actuators"][a]
    assert A["net_work_per_period"] == A["net_work"] and A["positive_work_per_period"] == A["positive_work"], A
assert open(sys.argv[2]).read().count("\n") == 1  # the header alone
EOF

cli_test_finish
