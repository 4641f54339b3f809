#!/usr/bin/env bash
# The design limits and the usable workspace end to end: cpmsim workspace's exit codes, its JSON
# against its CSV and against the closed-form usable set (written out here again), the refusals of
# bad options and outputs, the strokes in the trajectory checks and in excite. Run by ctest as:
#   bash design_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup design_cli_test "$@"

scenario strokes '[robot]
stroke = [[0.2, 0.7], [0.2, 0.7], [0.1, 0.5]]
design_margin = 0.3'

run workspace "$TMP/strokes.toml" --resolution 0.03 --refine 2 --json "$TMP/w.json" --csv "$TMP/w.csv"
result "workspace of a robot with strokes, the circle inside: exit 0" $RC
# The oracle: the usable set from the geometry (the law of cosines per limb, the strokes), and the
# file's rows against it; the JSON's counts and extremes against the rows.
"$PY" - "$TMP/w.json" "$TMP/w.csv" <<'PY'
import json, math, sys
import numpy as np
d = json.load(open(sys.argv[1]))
rows = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1, ndmin=2)
L, L1, L2, D = 0.105, 0.5, 0.373, 0.9144
lo, hi = np.array([0.2, 0.2, 0.1]), np.array([0.7, 0.7, 0.5])
def measures(q):
    x, y, z = q
    out = []
    for u, v in ((y - L, z), (z, x - L), (x, D - L - y)):
        c = (u * u + v * v - L1 * L1 - L2 * L2) / (2 * L1 * L2)
        out.append(math.sqrt(1 - c * c) if abs(c) <= 1 else -1.0)
    return out
assert d["schema"] == "cpmsim-workspace/1" and d["margin"] == 0.3 and d["robot"] == "plant"
assert d["box"]["min"] == [0.2, 0.2, 0.1] and d["box"]["max"] == [0.7, 0.7, 0.5]
assert d["volume_lower"] <= d["volume"] <= d["volume_upper"], d
assert 0 < d["volume_error_bound"] < 0.05 * d["volume"]
assert abs(d["box"]["volume"] - 0.5 * 0.5 * 0.4) < 1e-12
assert rows.shape == (d["usable_points"], 10), rows.shape
# Every grid centre of the box is in the file exactly when the closed form says it is usable.
h, n = d["resolution"], d["cells"]
listed = {tuple(np.rint((r[:3] - lo) / h - 0.5).astype(int)) for r in rows}
assert len(listed) == len(rows)
for i in range(n[0]):
    for j in range(n[1]):
        for k in range(n[2]):
            q = lo + h * (np.array([i, j, k]) + 0.5)
            m = measures(q)
            usable = min(m) >= 0.3 and all(lo <= q) and all(q <= hi)
            assert usable == ((i, j, k) in listed), (q, m)
for r in rows:
    m = measures(r[:3])
    assert abs(min(m) - r[3]) < 1e-9 and int(r[4]) == 1 + m.index(min(m)), r
assert d["min_measure"]["value"] == rows[:, 3].min()
assert d["max_mass_condition"]["value"] == rows[:, 5].max()
assert d["max_holding_force"]["value"] == np.abs(rows[:, 6:9]).max()
assert d["min_force_capability"]["value"] == rows[:, 9].min()
assert d["usable_extent"]["min"] == list(rows[:, :3].min(axis=0))
assert d["path"]["inside"] and d["path"]["first_outside_time"] is None
PY
result "workspace: the CSV's rows are the closed form's usable grid points, the JSON's figures theirs" $?

run workspace "$TMP/strokes.toml" --resolution 0.05 --margin 0.7 --json "$TMP/w7.json"
rc_is 4 && has "$OUT" "the task path LEAVES the usable workspace at t = "
result "a margin the circle does not keep: exit 4, and where it leaves" $?
"$PY" - "$TMP/w7.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
p = d["path"]
assert not p["inside"] and d["margin"] == 0.7
x, y, z = p["first_outside_point"]
L, L1, L2, D = 0.105, 0.5, 0.373, 0.9144
worst = min(math.sqrt(max(0.0, 1 - ((u * u + v * v - L1 * L1 - L2 * L2) / (2 * L1 * L2)) ** 2))
            for u, v in ((y - L, z), (z, x - L), (x, D - L - y)))
assert worst < 0.7, worst
# On the circle (centre (0.425, 0.425, 0.3), radius 0.175, omega pi/2) at that time.
t = p["first_outside_time"]
assert abs(x - (0.425 + 0.175 * math.cos(math.pi / 2 * t))) < 1e-9
assert abs(y - (0.425 + 0.175 * math.sin(math.pi / 2 * t))) < 1e-9
PY
result "the first point outside is on the circle at that time, and its least measure is below 0.7" $?

# --robot model measures the controller's model: a plant that carries a 2 kg payload needs more
# force to hold the platform.
run workspace "$SCN/robot_payload.toml" --resolution 0.06 --json "$TMP/plant.json"
run workspace "$SCN/robot_payload.toml" --resolution 0.06 --robot model --json "$TMP/model.json"
"$PY" - "$TMP/plant.json" "$TMP/model.json" <<'PY'
import json, sys
p, m = (json.load(open(f)) for f in sys.argv[1:])
assert p["robot"] == "plant" and m["robot"] == "model"
assert p["max_holding_force"]["value"] > m["max_holding_force"]["value"]
assert p["volume"] == m["volume"]  # the same lengths: the same usable set
PY
result "--robot plant and model: the payload raises the holding force, not the volume" $?

# Bad options and outputs: exit 2, the option named, nothing written.
run workspace "$TMP/strokes.toml" --margin 1 --json "$TMP/bad.json"
rc_is 2 && has "$ERR" "--margin = 1: must be in [0, 1)" && absent "$TMP/bad.json"
result "--margin 1: exit 2, named, no JSON" $?
run workspace "$TMP/strokes.toml" --refine 9
rc_is 2 && has "$ERR" "--refine = 9"
result "--refine 9: exit 2, named" $?
run workspace "$TMP/strokes.toml" --resolution 0
rc_is 2 && has "$ERR" "--resolution"
result "--resolution 0: exit 2, named" $?
run workspace "$TMP/strokes.toml" --resolution 1e-5
rc_is 2 && has "$ERR" "use a coarser resolution"
result "a grid too fine to hold: exit 2 before any work" $?
run workspace "$TMP/strokes.toml" --robot both
rc_is 2 && has "$ERR" "--robot both"
result "--robot both: exit 2, named" $?
run workspace "$TMP/strokes.toml" --json "$TMP/same" --csv "$TMP/same"
rc_is 2 && has "$ERR" "the same file for two outputs" && absent "$TMP/same"
result "--json and --csv on one file: exit 2, nothing written" $?
run workspace "$TMP/strokes.toml" --csv "$TMP/strokes.toml"
rc_is 2 && has "$ERR" "the same file as the input" && has "$TMP/strokes.toml" "design_margin = 0.3"
result "--csv over the scenario: exit 2, the scenario kept" $?
run workspace "$TMP/strokes.toml" --json "$TMP/ok.json" --csv "$TMP/no/such/dir/w.csv"
rc_is 2 && absent "$TMP/ok.json"
result "an unwritable --csv: exit 2, and no --json left behind" $?

# The strokes in the scenario: refused with the place, kept by the trajectory checks.
scenario badstroke '[robot]
stroke = [0.6, 0.2]'
run workspace "$TMP/badstroke.toml"
rc_is 2 && has "$ERR" "badstroke.toml:2:10: robot.stroke = [0.6, 0.2]" && has "$ERR" "minimum must be below the maximum"
result "stroke [max, min]: exit 2 with file, line, column and key" $?
run simulate "$SCN/paper_circle.toml" --set 'robot.stroke=[[0.3, 0.7], [0, 1], [0, 1]]'
rc_is 2 && has "$ERR" "slider 1 (x)" && has "$ERR" "outside its stroke robot.stroke[0] = [0.3, 0.7] m"
result "--set a stroke the circle leaves: exit 2 naming the slider" $?

# excite keeps the excitation inside the strokes; without them the same search leaves that box
# (so the check has teeth). The desired positions of the run of the written scenario are the
# oracle.
scenario excite_box '[robot]
stroke = [[0.3, 0.55], [0.3, 0.55], [0.2, 0.4]]
[trajectory]
type = "circle"
center = [0.425, 0.425, 0.3]
radius = 0.1'
grep -v stroke "$TMP/excite_box.toml" > "$TMP/excite_free.toml"
for s in box free; do
  run excite "$TMP/excite_$s.toml" --duration 5 --restarts 0 --max-evaluations 500 -o "$TMP/ex_$s.toml"
  run simulate "$TMP/ex_$s.toml" --csv "$TMP/ex_$s.csv"
done
"$PY" - "$TMP/ex_box.csv" "$TMP/ex_free.csv" <<'PY'
import sys
import numpy as np
lo, hi = np.array([0.3, 0.3, 0.2]), np.array([0.55, 0.55, 0.4])
def extent(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    q = np.column_stack([d["x_d"], d["y_d"], d["z_d"]])
    return q.min(axis=0), q.max(axis=0)
bmin, bmax = extent(sys.argv[1])
assert (bmin >= lo).all() and (bmax <= hi).all(), (bmin, bmax)
fmin, fmax = extent(sys.argv[2])
assert (fmin < lo).any() or (fmax > hi).any(), (fmin, fmax)
PY
result "excite: the excitation stays within the strokes (and leaves them without)" $?

# cpmsim design: the issue's search, small. The front is checked pairwise for dominance, and each
# member's figures are reproduced from its written scenario by other commands: the volume by
# `workspace` at the same grid (which exits 0: the path lies inside), the peak force by
# `inverse-dynamics`'s CSV, and the scenario's own design is placed by counting here.
DESIGN=(--vary robot.L1=0.35:0.65 --vary robot.L2=0.25:0.5 --objectives workspace_volume,peak_force
        --population 12 --generations 4)
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --threads 2 --json "$TMP/d.json" --csv "$TMP/d.csv" --scenario-out "$TMP/front" \
  --report "$TMP/d.html"
result "design of L1 and L2 for volume and peak force: exit 0" $RC
# The report's embedded data against the JSON of the same search: the same document (members,
# values, settings, baseline), the units of the keys and objectives; nothing loaded from outside.
"$PY" - "$TMP/d.json" "$TMP/d.html" <<'PY'
import json, re, sys
d = json.load(open(sys.argv[1]))
html = open(sys.argv[2]).read()
m = re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', html, re.S)
r = json.loads(m.group(1))
assert r["schema"] == "cpmsim-design-report/1", r["schema"]
g = r["design"]
for k in set(d) | set(g):
    if k in ("tool_version", "command"):
        continue
    assert d.get(k) == g.get(k), (k, d.get(k), g.get(k))
assert len(g["front"]) == len(d["front"]) >= 2
assert r["units"] == {"robot.L1": "m", "robot.L2": "m", "workspace_volume": "m^3", "peak_force": "N"}, r["units"]
assert r["command"] == d["command"] and r["tool_version"] == d["tool_version"]
assert not re.search(r'<script[^>]+src=|<link[^>]+href=', html), "an external resource"
PY
result "design --report: its data are the JSON's document (same members, same values) with the units" $?
# The chosen design's workspace on the page: by default the knee, computed here from the JSON's
# front by the documented rule, and its embedded workspace the very data `cpmsim workspace
# --report` embeds for that member's written scenario on the same grid (an independent run of the
# other command, on the file), whose volume is the member's workspace_volume objective.
"$PY" - "$TMP/d.json" "$TMP/d.html" > "$TMP/knee.txt" <<'PY'
import json, math, re, sys
d = json.load(open(sys.argv[1]))
html = open(sys.argv[2]).read()
r = json.loads(re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', html, re.S).group(1))
objs = d["objectives"]
front = d["front"]
def u(m, o):
    vals = [f["objectives"][o["name"]] for f in front]
    best, worst = (max(vals), min(vals)) if o["sense"] == "max" else (min(vals), max(vals))
    return 0.0 if best == worst else (m["objectives"][o["name"]] - best) / (worst - best)
dist = [math.sqrt(sum(u(m, o) ** 2 for o in objs)) for m in front]
knee = min(range(len(front)), key=lambda i: (dist[i], i))
c = r["chosen"]
assert c["member"] == knee and c["label"] == "front_%03d" % knee, (c["member"], knee, dist)
assert c["design"] == front[knee]["design"] and c["objectives"] == front[knee]["objectives"]
assert c["rule"].startswith("the knee")
assert c["workspace"]["workspace"]["resolution"] == d["resolution"] and c["workspace"]["workspace"]["refine"] == d["refine"]
print(knee)
PY
result "design --report: the chosen member is the knee of the JSON's front, named with its design" $?
KNEE=$(cat "$TMP/knee.txt")
run workspace "$(printf "%s/front/front_%03d.toml" "$TMP" "${KNEE:-0}")" --resolution 0.04 --refine 2 --json "$TMP/k_ws.json" --report "$TMP/k_ws.html"
"$PY" - "$TMP/d.html" "$TMP/k_ws.html" "$TMP/k_ws.json" <<'PY'
import json, re, sys
def data(f):
    html = open(f).read()
    return json.loads(re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', html, re.S).group(1))
c = data(sys.argv[1])["chosen"]
w = data(sys.argv[2])
assert w["schema"] == "cpmsim-workspace-report/1"
for k in ("robot_label", "model", "robot", "workspace", "points", "path"):
    assert c["workspace"][k] == w[k], k
assert c["workspace"]["points"]["n"] == w["workspace"]["usable_points"] > 100
j = json.load(open(sys.argv[3]))
assert j["volume"] == c["objectives"]["workspace_volume"] == c["workspace"]["workspace"]["volume"]
assert j["path"]["inside"] and c["workspace"]["path"]["inside"]
PY
result "design --report: the chosen member's workspace is cpmsim workspace --report's for its written scenario" $?
# --choose: out of the front refused after the search, its journal kept; with --resume the page
# shows that member, the search read from the journal.
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --report "$TMP/c.html" --choose 999
rc_is 2 && has "$ERR" "--choose 999: the front has" && has "$ERR" "--resume $TMP/c.html.partial" && absent "$TMP/c.html" \
  && [ -f "$TMP/c.html.partial" ]
result "design --choose 999: exit 2 after the search, nothing written, its journal kept and named" $?
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --report "$TMP/c.html" --choose 1 --report-resolution 0.06 --resume "$TMP/c.html.partial"
rc_is 0 && has "$OUT" "read from the journal" && has "$OUT" "the report shows front_001's usable workspace (--choose)" && absent "$TMP/c.html.partial"
result "design --choose 1 --resume: exit 0, the evaluations read from the journal" $?
"$PY" - "$TMP/c.html" "$TMP/d.json" <<'PY'
import json, re, sys
html = open(sys.argv[1]).read()
r = json.loads(re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', html, re.S).group(1))
d = json.load(open(sys.argv[2]))
c = r["chosen"]
assert r["design"]["front"] == d["front"]
assert c["member"] == 1 and c["rule"] == "--choose 1" and c["design"] == d["front"][1]["design"]
assert c["workspace"]["workspace"]["resolution"] == 0.06
assert c["workspace"]["robot"]["L1"] == d["front"][1]["design"]["robot.L1"]
PY
result "design --choose 1 --report-resolution 0.06: the page shows member 1 on that grid" $?
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --json "$TMP/nc.json" --choose 1
rc_is 2 && has "$ERR" "--choose: chooses the workspace the report shows; give --report" && absent "$TMP/nc.json"
result "design --choose without --report: exit 2 before the search" $?
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --threads 1 --json "$TMP/d1.json"
json "$TMP/d.json" "d['front'] == json.load(open('$TMP/d1.json'))['front'] and d['baseline'] == json.load(open('$TMP/d1.json'))['baseline']"
result "design: the same front on 1 and 2 threads" $?
ok_members=0
n=$("$PY" -c "import json; print(len(json.load(open('$TMP/d.json'))['front']))")
for i in $(seq 0 $((n - 1))); do
  f=$(printf "%s/front/front_%03d.toml" "$TMP" "$i")
  "$BIN" workspace "$f" --resolution 0.04 --refine 2 --json "$TMP/m_ws.json" >/dev/null 2>&1 || continue
  "$BIN" inverse-dynamics "$f" --csv "$TMP/m_id.csv" >/dev/null 2>&1 || continue
  "$PY" - "$TMP/d.json" "$i" "$TMP/m_ws.json" "$TMP/m_id.csv" <<'PY' || continue
import json, sys
import numpy as np
d = json.load(open(sys.argv[1]))
m = d["front"][int(sys.argv[2])]
ws = json.load(open(sys.argv[3]))
F = np.genfromtxt(sys.argv[4], delimiter=",", names=True)
peak = max(np.abs(F[c]).max() for c in ("F_x", "F_y", "F_z"))
assert ws["volume"] == m["objectives"]["workspace_volume"], (ws["volume"], m)
assert abs(peak - m["objectives"]["peak_force"]) <= 1e-12 * peak, (peak, m)
assert ws["scenario"]["robot"]["L1"] == m["design"]["robot.L1"]
PY
  ok_members=$((ok_members + 1))
done
[ "$n" -ge 2 ] && [ "$ok_members" -eq "$n" ]
result "design: every front member's volume and peak force reproduced by workspace and inverse-dynamics ($ok_members of $n)" $?
"$PY" - "$TMP/d.json" "$TMP/d.csv" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
front = d["front"]
def dominates(a, b):
    # volume maximised, peak force minimised
    ge = a["workspace_volume"] >= b["workspace_volume"] and a["peak_force"] <= b["peak_force"]
    gt = a["workspace_volume"] > b["workspace_volume"] or a["peak_force"] < b["peak_force"]
    return ge and gt
objs = [m["objectives"] for m in front]
for i, a in enumerate(objs):
    for j, b in enumerate(objs):
        assert i == j or not dominates(a, b), (a, b)
for m in front:
    assert m["feasible"] and 0.35 <= m["design"]["robot.L1"] <= 0.65 and 0.25 <= m["design"]["robot.L2"] <= 0.5
base = d["baseline"]
assert base["design"] == {"robot.L1": 0.5, "robot.L2": 0.373} and base["feasible"]
count = sum(dominates(a, base["objectives"]) for a in objs)
assert base["dominated_by"] == count and base["on_front"] == (count == 0), (base, count)
rows = open(sys.argv[2]).read().splitlines()
assert rows[0] == "member,robot.L1,robot.L2,workspace_volume,peak_force,feasible"
assert len(rows) == len(front) + 2 and rows[-1].startswith("scenario,0.5,0.373,")
PY
result "design: the front is non-dominated pairwise, in its box, and the scenario's design placed by count" $?
# The scenario's own figures, by the same commands on the paper's scenario.
run workspace "$SCN/paper_circle.toml" --resolution 0.04 --refine 2 --json "$TMP/p_ws.json"
run inverse-dynamics "$SCN/paper_circle.toml" --csv "$TMP/p_id.csv"
"$PY" - "$TMP/d.json" "$TMP/p_ws.json" "$TMP/p_id.csv" <<'PY'
import json, sys
import numpy as np
base = json.load(open(sys.argv[1]))["baseline"]["objectives"]
F = np.genfromtxt(sys.argv[3], delimiter=",", names=True)
assert json.load(open(sys.argv[2]))["volume"] == base["workspace_volume"]
peak = max(np.abs(F[c]).max() for c in ("F_x", "F_y", "F_z"))
assert abs(peak - base["peak_force"]) <= 1e-12 * peak
PY
result "design: the scenario's own volume and peak force are workspace's and inverse-dynamics'" $?

# The path objectives: the least singularity measure and the joints' peak force of a member,
# from inverse-dynamics --joint-forces (the norms of the nine joints' columns) and from the
# closed form of |sin| along the circle.
run design "$SCN/paper_circle.toml" --vary robot.L2=0.3:0.45 --objectives min_singularity,joint_force \
  --population 8 --generations 2 --json "$TMP/j.json" --scenario-out "$TMP/jfront"
result "design for the singularity margin and the joints' force: exit 0" $RC
run inverse-dynamics "$TMP/jfront/front_000.toml" --joint-forces --csv "$TMP/j_id.csv"
"$PY" - "$TMP/j.json" "$TMP/j_id.csv" <<'PY'
import json, math, sys
import numpy as np
m = json.load(open(sys.argv[1]))["front"][0]
F = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
peak = 0.0
for j in ("A", "M", "B"):
    for i in (1, 2, 3):
        peak = max(peak, np.sqrt(F[f"F{j}{i}_x"] ** 2 + F[f"F{j}{i}_y"] ** 2 + F[f"F{j}{i}_z"] ** 2).max())
assert abs(peak - m["objectives"]["joint_force"]) <= 1e-9 * peak, (peak, m)
L, L1, D, L2 = 0.105, 0.5, 0.9144, m["design"]["robot.L2"]
least = 2.0
for t in F["t"]:
    x, y, z = 0.425 + 0.175 * math.cos(math.pi / 2 * t), 0.425 + 0.175 * math.sin(math.pi / 2 * t), 0.3
    for u, v in ((y - L, z), (z, x - L), (x, D - L - y)):
        c = (u * u + v * v - L1 * L1 - L2 * L2) / (2 * L1 * L2)
        least = min(least, math.sqrt(1 - c * c))
assert abs(least - m["objectives"]["min_singularity"]) < 1e-9, (least, m)
PY
result "design: a member's joint force is inverse-dynamics --joint-forces', its margin the closed form's" $?

# Masses that follow the lengths: the paper's link 1 and link 2 per metre (1.892994 / 0.5 and
# 0.695528 / 0.373 kg/m). Every written design has m1 = rho1 L1 and m2 = rho2 L2, and its peak force
# is inverse-dynamics' on that file; the scenario's own design keeps the paper's masses (the
# densities are the paper's), so its figures are the run's without densities.
RHO1=3.785988
RHO2=1.8646863270777480
run design "$SCN/paper_circle.toml" --vary robot.L1=0.35:0.65 --vary robot.L2=0.25:0.5 \
  --objectives workspace_volume,peak_force --population 8 --generations 2 \
  --link1-density $RHO1 --link2-density $RHO2 --json "$TMP/rho.json" --scenario-out "$TMP/rho"
result "design with link densities: exit 0" $RC
run inverse-dynamics "$TMP/rho/front_000.toml" --csv "$TMP/rho_id.csv"
"$PY" - "$TMP/rho.json" "$TMP/rho/front_000.toml" "$TMP/rho_id.csv" $RHO1 $RHO2 "$TMP/p_id.csv" <<'PY'
import json, sys, tomllib
import numpy as np
d = json.load(open(sys.argv[1]))
robot = tomllib.load(open(sys.argv[2], "rb"))["robot"]
rho1, rho2 = float(sys.argv[4]), float(sys.argv[5])
m = d["front"][0]
assert robot["L1"] == m["design"]["robot.L1"] and robot["L2"] == m["design"]["robot.L2"]
assert robot["m1"] == rho1 * robot["L1"] and robot["m2"] == rho2 * robot["L2"], robot
assert d["link1_density"] == rho1 and d["link2_density"] == rho2
F = np.genfromtxt(sys.argv[3], delimiter=",", names=True)
peak = max(np.abs(F[c]).max() for c in ("F_x", "F_y", "F_z"))
assert abs(peak - m["objectives"]["peak_force"]) <= 1e-12 * peak, (peak, m)
# The scenario's design: its masses are the paper's to rounding, so its peak force is the one
# inverse-dynamics gives for the paper's scenario.
P = np.genfromtxt(sys.argv[6], delimiter=",", names=True)
paper_peak = max(np.abs(P[c]).max() for c in ("F_x", "F_y", "F_z"))
assert abs(d["baseline"]["objectives"]["peak_force"] - paper_peak) <= 1e-9 * paper_peak, d["baseline"]
PY
result "design with densities: each design's masses follow its lengths, its peak force inverse-dynamics'" $?
run design "$SCN/paper_circle.toml" --vary robot.m1=1:3 --objectives peak_force --link1-density 3
rc_is 2 && has "$ERR" "--link1-density and --vary robot.m1"
result "design: a density and its mass varied together is refused" $?

# A folder given with a trailing slash is that folder (its parent must exist), its journal beside it.
run design "$SCN/paper_circle.toml" --vary robot.L1=0.35:0.65 --objectives workspace_volume,peak_force \
  --population 8 --generations 1 --resolution 0.08 --scenario-out "$TMP/slash/"
rc_is 0 && [ -f "$TMP/slash/front_000.toml" ] && absent "$TMP/slash.partial"
result "design --scenario-out DIR/: the folder made, the journal removed" $?

# Refusals: exit 2, named.
run design "$SCN/paper_circle.toml" "${DESIGN[@]}" --json "$TMP/r.json" --report "$TMP/no/such/r.html"
rc_is 2 && has "$ERR" "no/such" && absent "$TMP/r.json" && absent "$TMP/r.json.partial"
result "design --report into a missing folder: exit 2 before the search, nothing written" $?
run design "$SCN/paper_circle.toml" --vary robot.X=1:2 --objectives peak_force
rc_is 2 && has "$ERR" "--vary robot.X=1:2: the key is not a design key"
result "design --vary of an unknown key: exit 2, named" $?
run design "$SCN/paper_circle.toml" --vary robot.L1=0.6:0.4 --objectives peak_force
rc_is 2 && has "$ERR" "the minimum must be below the maximum"
result "design --vary with min > max: exit 2" $?
run design "$SCN/paper_circle.toml" --vary robot.L1=0.4:0.6 --objectives speed
rc_is 2 && has "$ERR" "--objectives speed: expected workspace_volume"
result "design --objectives speed: exit 2, the valid names listed" $?
run design "$SCN/paper_circle.toml" --vary robot.L1=0.4:0.6 --objectives peak_force,workspace_volume --population 10
rc_is 2 && has "$ERR" "--population = 10: NSGA-II needs a multiple of 4"
result "design --population 10: exit 2" $?
run design "$SCN/robot_payload.toml" --vary robot.L1=0.4:0.6 --objectives peak_force --json "$TMP/no.json"
rc_is 2 && has "$ERR" "[plant] has robot keys of its own" && absent "$TMP/no.json"
result "design of a scenario whose [plant] has its own robot: exit 2, nothing written" $?

cli_test_finish
