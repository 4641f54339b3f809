#!/usr/bin/env bash
# --joint-forces of inverse-dynamics and simulate end to end (docs/joint-forces.md): the 27
# columns FA1_x ... FB3_z follow the usual ones; the printed and JSON peaks are the maxima of
# |F| over the CSV's rows, at their times; the platform's balance sum_i F_Bi + m4 g = m4 q''
# holds in inverse-dynamics' CSV with q'' of the circle, computed here from its formula; without
# the flag every output is the same as with it, less the new columns, lines and key; the MuJoCo
# plant and a robot given by base parameters are refused with exit 2 naming the option.
# Usage: bash joint_forces_cli_test.sh <path-to-cpmsim> <repo-root>
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup joint_forces_cli "$@"

paper="$SCN/paper_circle.toml"

# inverse-dynamics: with and without the flag.
run inverse-dynamics "$paper" --csv "$TMP/id.csv"
cp "$OUT" "$TMP/id.txt"
run inverse-dynamics "$paper" --joint-forces --csv "$TMP/id_jf.csv"
result "inverse-dynamics --joint-forces exits 0" $RC
cp "$OUT" "$TMP/id_jf.txt"
"$PY" - "$TMP/id.csv" "$TMP/id_jf.csv" "$TMP/id.txt" "$TMP/id_jf.txt" <<'PY'
import csv, math, sys
import numpy as np
plain = list(csv.reader(open(sys.argv[1])))
full = list(csv.reader(open(sys.argv[2])))
names = [f"F{j}{i}_{a}" for j in "AMB" for i in (1, 2, 3) for a in "xyz"]
assert full[0] == plain[0] + names, full[0]
# The usual columns unchanged, value for value (the same text).
assert [r[: len(plain[0])] for r in full] == plain, "the usual columns differ"
h = {n: k for k, n in enumerate(full[0])}
rows = np.array([[float(v) for v in r] for r in full[1:]])
t = rows[:, h["t"]]
# The paper's circle (scenarios/paper_circle.toml): x = 0.425 + 0.175 cos(w t),
# y = 0.425 + 0.175 sin(w t), z = 0.3, w = pi/2; m4 = 0.3 kg, gravity (0, 0, 9.81).
w = math.pi / 2
qdd = np.stack([-0.175 * w * w * np.cos(w * t), -0.175 * w * w * np.sin(w * t), 0 * t], axis=1)
m4, g = 0.3, np.array([0.0, 0.0, 9.81])
FB = sum(rows[:, [h[f"FB{i}_{a}"] for a in "xyz"]] for i in (1, 2, 3))
res = FB + m4 * g - m4 * qdd
scale = max(np.abs(FB).max(), m4 * 9.81)
assert np.abs(res).max() < 1e-9 * scale, ("platform balance", np.abs(res).max())
# The printed peaks: the maxima of |F| over the rows, at their times.
printed = {}
for line in open(sys.argv[4]):
    p = line.split()
    # "    A1  slider 1 on link 1 of limb 1    25.326 N at t = 3.002 s"
    if len(p) > 7 and p[0][:1] in "AMB" and p[0][1:] in ("1", "2", "3") and p[-6] == "N":
        printed[p[0]] = (float(p[-7]), float(p[-2]))
assert len(printed) == 9, printed
for j in "AMB":
    for i in (1, 2, 3):
        n = np.linalg.norm(rows[:, [h[f"F{j}{i}_{a}"] for a in "xyz"]], axis=1)
        k = int(np.argmax(n))
        peak, at = printed[f"{j}{i}"]
        assert abs(peak - n[k]) <= 5e-4, (j, i, peak, n[k])
        assert abs(at - t[k]) <= 5e-4, (j, i, at, t[k])
# The summary: the same lines as without the flag, and then the joint forces' ten.
a = open(sys.argv[3]).read().splitlines()
b = open(sys.argv[4]).read().splitlines()
assert b[: len(a)] == a and len(b) == len(a) + 10, (a, b)
PY
result "inverse-dynamics: columns, platform balance, printed peaks, usual output unchanged" $?

# simulate: with and without the flag, CSV and JSON.
run simulate "$paper" --csv "$TMP/sim.csv" --json "$TMP/sim.json"
cp "$OUT" "$TMP/sim.txt"
run simulate "$paper" --joint-forces --csv "$TMP/sim_jf.csv" --json "$TMP/sim_jf.json"
result "simulate --joint-forces exits 0" $RC
cp "$OUT" "$TMP/sim_jf.txt"
"$PY" - "$TMP/sim.csv" "$TMP/sim_jf.csv" "$TMP/sim.json" "$TMP/sim_jf.json" "$TMP/sim.txt" "$TMP/sim_jf.txt" <<'PY'
import csv, json, sys
import numpy as np
plain = list(csv.reader(open(sys.argv[1])))
full = list(csv.reader(open(sys.argv[2])))
names = [f"F{j}{i}_{a}" for j in "AMB" for i in (1, 2, 3) for a in "xyz"]
assert full[0] == plain[0] + names, full[0]
assert [r[: len(plain[0])] for r in full] == plain, "the trace's usual columns differ"
h = {n: k for k, n in enumerate(full[0])}
rows = np.array([[float(v) for v in r] for r in full[1:]])
t = rows[:, h["t"]]
j0 = json.load(open(sys.argv[3]))
j1 = json.load(open(sys.argv[4]))
jf = j1.pop("joint_forces")
for d in (j0, j1):
    d.pop("command")  # the command line, which differs by the flag
assert j0 == j1, "the JSON differs beyond joint_forces"
assert jf["robot"] == "plant"
peaks = jf["peaks"]
assert sorted(peaks) == sorted(f"{j}{i}" for j in "AMB" for i in (1, 2, 3)), peaks
for j in "AMB":
    for i in (1, 2, 3):
        n = np.linalg.norm(rows[:, [h[f"F{j}{i}_{a}"] for a in "xyz"]], axis=1)
        k = int(np.argmax(n))
        p = peaks[f"{j}{i}"]
        # The CSV holds each component to the last bit: the norm agrees to rounding.
        assert abs(p["peak"] - n[k]) <= 1e-12 * n[k], (j, i, p, n[k])
        assert p["time"] == t[k], (j, i, p, t[k])
# The platform's balance with q'' by central differences of the trace's velocity: to the
# difference's error, O(dt_s^2 q''') with 1 ms samples, about 1e-6 m/s^2 here (a wrong sign or
# mass is O(1) N off).
m4, g = 0.3, np.array([0.0, 0.0, 9.81])
v = rows[:, [h["vx"], h["vy"], h["vz"]]]
dt = t[1] - t[0]
qdd = (v[2:] - v[:-2]) / (2 * dt)
FB = sum(rows[1:-1, [h[f"FB{i}_{a}"] for a in "xyz"]] for i in (1, 2, 3))
res = np.abs(FB + m4 * g - m4 * qdd)
# Away from the start, where the loop's transient makes q'' change fastest.
assert res[t[1:-1] > 0.1].max() < 1e-3, res[t[1:-1] > 0.1].max()
a = open(sys.argv[5]).read().splitlines()
b = open(sys.argv[6]).read().splitlines()
extra = [l for l in b if l not in a]
assert len(extra) == 10 and extra[0].lstrip().startswith("joint forces"), extra
assert [l for l in b if l in a] == a, "the summary's usual lines differ"
PY
result "simulate: columns, JSON peaks = CSV maxima, balance, usual outputs unchanged" $?

# The report has the section with the flag and not without it.
if [ -d "$ROOT/web/node_modules/uplot" ]; then
  run simulate "$paper" --joint-forces --report "$TMP/r.html"
  result "simulate --joint-forces --report exits 0" $RC
  check "the report has the joint forces' data" has "$TMP/r.html" '"joint_forces"'
  run simulate "$paper" --report "$TMP/r0.html"
  check "a report without the flag has none" bash -c "! grep -qF '\"joint_forces\"' '$TMP/r0.html'"
fi

# Refusals: exit 2, naming the option.
run simulate "$paper" --joint-forces --plant mujoco
if grep -qF "MuJoCo" "$ERR" && ! grep -qF -- "--joint-forces" "$ERR"; then
  ok "no MuJoCo in this build: refused as before"
else
  check "simulate --joint-forces --plant mujoco exits 2" rc_is 2
  check "... naming the options" has "$ERR" "--joint-forces on the MuJoCo plant (--plant mujoco"
fi
scenario base "[robot]
A = 1.9
B = 0.15
C = 6.3
E = 37.3"
run inverse-dynamics "$TMP/base.toml" --joint-forces
check "a robot by base parameters: exit 2" rc_is 2
check "... naming the option and why" has "$ERR" "--joint-forces: the plant's robot is given by its base parameters"

cli_test_finish
