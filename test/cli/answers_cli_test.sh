#!/usr/bin/env bash
# Answers that should not look like success: warnings on stderr and in the JSON ("warnings"),
# feasibility's exit 4 on an infeasible path, table3's sentences against its own JSON ratios,
# and postures' cond(M) and tie-break order. Run by ctest as:
#   bash answers_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup answers_cli_test "$@"

# ---- warnings: none on the paper's scenario --------------------------------------------------
run simulate "$SCN/paper_circle.toml" --json "$TMP/paper.json"
[ $RC -eq 0 ] && ! has "$TMP/err" "warning" && json "$TMP/paper.json" "d['warnings'] == []"
result "simulate paper_circle: no warning, \"warnings\": []" $?

# ---- saturated most of the time --------------------------------------------------------------
# PD on one turn at 8x the paper's speed with 41 N (gravity alone needs 40 N on z).
scenario saturated '[actuators]
max_force = 41.0
[trajectory]
omega = 12.566370614359172
duration = 0.5
[controller]
type = "pd"
kp = 12691.0
kd = 436.0'
run simulate "$TMP/saturated.toml" --json "$TMP/saturated.json"
[ $RC -eq 0 ] && has "$TMP/err" "cpmsim: warning: an actuator is at its force limit in" &&
  json "$TMP/saturated.json" "d['metrics']['saturated_fraction'] > 0.5 and 'at its force limit' in d['warnings'][0] and not d['health']['healthy'] and 'saturation' in d['health']['violations'] and any(w.startswith('not healthy: ') for w in d['warnings'])"
result "a run saturated most of the time warns and is not healthy (stderr and JSON)" $?

# ---- settle_time after the run ---------------------------------------------------------------
scenario settle '[simulation]
settle_time = 5.0'
run simulate "$TMP/settle.toml" --json "$TMP/settle.json"
[ $RC -eq 0 ] && has "$TMP/err" "cpmsim: warning: simulation.settle_time = 5 s is after the run's last sample" &&
  json "$TMP/settle.json" "d['metrics']['max_position_error_after_settle'] == 0 and any('covers no sample' in w for w in d['warnings'])"
result "settle_time > duration warns: the metric covers no sample" $?

# ---- omega in degrees ------------------------------------------------------------------------
scenario deg90 '[trajectory]
omega = 90.0'
run feasibility "$TMP/deg90.toml" --json "$TMP/deg90.json"
has "$TMP/err" "cpmsim: warning: trajectory.omega = 90 rad/s looks like degrees per second" &&
  json "$TMP/deg90.json" "any('trajectory.omega = 90 rad/s' in w for w in d['warnings'])"
result "omega = 90 warns (feasibility)" $?
run simulate "$TMP/deg90.toml" --json "$TMP/deg90_sim.json"
has "$TMP/err" "trajectory.omega = 90 rad/s looks like degrees" &&
  json "$TMP/deg90_sim.json" "any('trajectory.omega = 90' in w for w in d['warnings'])"
result "omega = 90 warns (simulate)" $?
for w in 1.5707963267948966 6.283185307179586; do
  scenario rad "[trajectory]
omega = $w"
  run feasibility "$TMP/rad.toml" --json "$TMP/rad.json"
  [ $RC -eq 0 ] && ! has "$TMP/err" "warning" && json "$TMP/rad.json" "d['warnings'] == []"
  result "omega = $w does not warn" $?
done

# ---- feasibility: an infeasible path exits 4 ---------------------------------------------------
scenario fast '[trajectory]
omega = 12.566370614359172
duration = 0.5'
run feasibility "$TMP/fast.toml" --json "$TMP/fast.json"
[ $RC -eq 4 ] && has "$TMP/out" "INFEASIBLE" && json "$TMP/fast.json" "d['feasible'] is False and d['max_speed_factor'] < 1"
result "feasibility on an infeasible path exits 4 (rc=$RC), JSON written" $?
run feasibility "$TMP/deg90.toml"
[ $RC -eq 4 ]
result "feasibility at omega = 90 rad/s exits 4 (rc=$RC)" $?
run feasibility "$SCN/paper_circle.toml" --json "$TMP/feas_ok.json"
[ $RC -eq 0 ] && json "$TMP/feas_ok.json" "d['feasible'] and d['warnings'] == []"
result "feasibility on a feasible path exits 0, no warning" $?

# ---- table3: every sentence follows the numbers -------------------------------------------------
# The velocity sentence expected from the JSON ratios (formatted here, 3 decimals), against the
# printed paragraph (lines joined) and the JSON's "conclusions".
table3_sentences='
import json, sys
d = json.load(open(sys.argv[1]))
text = " ".join(open(sys.argv[2]).read().split())
rows = d["results"]
v = [r["velocity_rsme"] / r["paper_velocity_rsme"] for r in rows]
rng = "%.3f to %.3f times" % (min(v), max(v))
if all(x > 1 for x in v):
    want = "The velocity RSMEs are all higher than the paper\x27s: " + rng + "."
    assert "lower than the paper" not in text, "a lower claim the ratios contradict"
elif all(x < 1 for x in v):
    want = "The velocity RSMEs are all lower than the paper\x27s: " + rng + "."
    assert "higher than the paper" not in text
else:
    want = "The velocity RSMEs are " + rng + " the paper\x27s:"
assert want in text, (want, text)
assert any(s.startswith(want) for s in d["conclusions"]), d["conclusions"]
p = [r["position_rsme"] for r in rows]
q = [r["paper_position_rsme"] for r in rows]
same = sorted(range(4), key=lambda i: -p[i]) == sorted(range(4), key=lambda i: -q[i])
assert ("come out in the paper\x27s order" in text) == same, (same, text)
assert ("do not come out in the paper\x27s order" in text) == (not same), (same, text)
assert d["warnings"] == [] and all(r["warnings"] == [] for r in rows), d["warnings"]
'
run table3 --sample-rate 10 --json "$TMP/t3_10.json"
[ $RC -eq 0 ] && json "$TMP/t3_10.json" "all(r['velocity_rsme'] > r['paper_velocity_rsme'] for r in d['results'])" &&
  "$PY" -c "$table3_sentences" "$TMP/t3_10.json" "$TMP/out"
result "table3 --sample-rate 10: velocity RSMEs above the paper's and no 'lower' claim" $?
run table3 --json "$TMP/t3.json"
[ $RC -eq 0 ] && "$PY" -c "$table3_sentences" "$TMP/t3.json" "$TMP/out"
result "table3: the sentences match the JSON ratios" $?
run table3 --sample-rate 1 --json "$TMP/t3_1.json"
[ $RC -eq 0 ] && has "$TMP/err" "cpmsim: warning: the metrics cover only 5 planned samples" &&
  json "$TMP/t3_1.json" "any('only 5 planned samples' in w for w in d['warnings'])"
result "table3 --sample-rate 1: warns that 5 samples are too few" $?

# ---- postures: cond(M) differs, and the tie-break order ------------------------------------------
run postures "$SCN/paper_circle.toml" --json "$TMP/post.json"
[ $RC -eq 0 ] && "$PY" - "$TMP/post.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
rows = d["results"]
cond = [r["max_mass_condition"] for r in rows]
assert len(set(cond)) == 8, cond
assert len({r["min_singularity_measure"] for r in rows}) == 1
# The documented order: position RSME, then cond(M), then the index; rows that complete and
# whose path needs at most max_force (120 N) only.
ok = [k for k, r in enumerate(rows)
      if r["status"]["code"] == "ok" and r["peak_inverse_dynamics_force"] <= 120.0]
best = min(ok, key=lambda k: (rows[k]["position_rsme"], rows[k]["max_mass_condition"], k))
assert d["best"] == rows[best]["posture"], (d["best"], rows[best]["posture"])
assert "cond(M)" in d["criterion"], d["criterion"]
assert d["warnings"] == [] and all(r["warnings"] == [] for r in rows)
EOF
result "postures: 8 distinct cond(M), best by (RSME, cond(M), index)" $?
has "$TMP/out" "cond(M)" && has "$TMP/out" "min |s12| (the singularity margin) is the same for every posture"
result "postures: the table shows cond(M) and says why min |s12| is the same" $?

# ---- tune: the warnings keys --------------------------------------------------------------------
run tune "$SCN/paper_circle.toml" --controller pd --json "$TMP/tune.json"
[ $RC -eq 0 ] && json "$TMP/tune.json" "d['warnings'] == [] and d['results'][0]['warnings'] == []"
result "tune: \"warnings\" at the top and per result" $?

# ---- retime: the written scenario runs within the limit ------------------------------------------
run retime "$SCN/line.toml" --json "$TMP/rt.json" --scenario-out "$TMP/rt.toml"
[ $RC -eq 0 ] && has "$TMP/out" "time-optimal duration T*" && has "$TMP/out" "uniform time scaling" &&
  "$PY" - "$TMP/rt.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["schema"] == "cpmsim-retime/1"
assert 0 < d["optimal_duration"] <= d["written_duration"] and d["uniform_duration"] > d["optimal_duration"]
assert abs(d["uniform_over_optimal"] - d["uniform_duration"] / d["optimal_duration"]) < 1e-12
assert d["limit"] == d["max_force"] * (1 - d["margin"]) and d["check"]["worst_force_ratio"] <= 1.0
assert d["limiting_actuator"] in (1, 2, 3)
g = d["grid"]
assert len(g) == 201 and g[0]["t"] == 0 and g[-1]["bound"] == "rest"
assert all(p["bound"] in ("x", "y", "z", "speed", "envelope") for p in g[:-1])
# every point bound by an actuator has it at the limit
axis = {"x": 0, "y": 1, "z": 2}
for p in g[:-1]:
    if p["bound"] in axis:
        assert abs(abs(p["force"][axis[p["bound"]]]) - d["limit"]) <= 1e-6 * d["limit"], p
EOF
result "retime of line.toml: T*, T_uniform and the ratio, the grid's bounds at the limit" $?
run simulate "$TMP/rt.toml" --json "$TMP/rt_sim.json"
[ $RC -eq 0 ] && "$PY" - "$TMP/rt_sim.json" "$TMP/rt.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1])); r = json.load(open(sys.argv[2]))
assert s["status"]["code"] == "ok" and s["scenario"]["trajectory"]["type"] == "retimed"
assert abs(s["scenario"]["trajectory"]["timing"]["time"][-1] - r["written_duration"]) < 1e-12
# no evaluation asked for more than max_force (none saturated)
assert s["saturated_evaluations"] == 0, s["saturated_evaluations"]
EOF
result "retime --scenario-out: simulate runs it, the requested force within max_force" $?
run retime "$SCN/paper_circle.toml" --margin 1.5
[ $RC -eq 2 ] && has "$ERR" "--margin = 1.5"
result "retime --margin 1.5: exit 2 naming the option" $?
cp "$SCN/line.toml" "$TMP/line_in.toml"
run retime "$TMP/line_in.toml" --scenario-out "$TMP/line_in.toml"
[ $RC -eq 2 ] && cmp -s "$SCN/line.toml" "$TMP/line_in.toml"
result "retime --scenario-out over its own input: exit 2, the input intact" $?
printf '[actuators]\nmax_speed = [0.1, -1, 0.1]\n' > "$TMP/vbad.toml"
run retime "$TMP/vbad.toml"
[ $RC -eq 2 ] && has "$ERR" "actuators.max_speed[1]" && has "$ERR" "vbad.toml:2"
result "actuators.max_speed with a negative entry: exit 2 at its line" $?

# ---- size: the limit found, and one step lower, checked by simulate's own runs ------------------
SZ=(--set controller.type=pd_feedforward --set simulation.duration=2)
run size "$SCN/paper_circle.toml" "${SZ[@]}" --json "$TMP/size.json"
[ $RC -eq 0 ] && has "$TMP/out" "meets it" && has "$TMP/out" "does not" &&
  json "$TMP/size.json" "d['schema'] == 'cpmsim-size/1' and d['found'] and d['spec'] == 1e-5 and d['below']['max_force'] == d['max_force'] - 0.5 and d['at']['meets'] and not d['below']['meets']"
result "size: a limit that meets the spec and one 0.5 N lower that does not" $?
F=$("$PY" -c "import json; print(json.load(open('$TMP/size.json'))['max_force'])")
FB=$("$PY" -c "import json; print(json.load(open('$TMP/size.json'))['max_force'] - 0.5)")
"$BIN" simulate "$SCN/paper_circle.toml" "${SZ[@]}" --set actuators.max_force="$F" --json "$TMP/sz_at.json" >/dev/null 2>&1
"$BIN" simulate "$SCN/paper_circle.toml" "${SZ[@]}" --set actuators.max_force="$FB" --json "$TMP/sz_below.json" >/dev/null 2>&1
"$PY" - "$TMP/sz_at.json" "$TMP/sz_below.json" <<'EOF' 2>>"$ERR"
import json, sys
ok = lambda d: d["status"]["code"] == "ok" and d["health"]["healthy"] and d["metrics"]["max_position_error_after_settle"] < 1e-5
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert ok(a) and not ok(b), (a["metrics"]["max_position_error_after_settle"], b["metrics"]["max_position_error_after_settle"])
EOF
result "size: simulate at the limit meets the spec and is healthy, 0.5 N lower it does not" $?
# docs/design-questions.md quotes this run's figures.
F0=$("$PY" -c "print('%g' % $F)"); FB0=$("$PY" -c "print('%g' % $FB)")
grep -q "meets the spec down to $F0 N and not at $FB0 N" "$ROOT/docs/design-questions.md"
result "size: the figures of docs/design-questions.md ($F0 N, $FB0 N) are this run's" $?
run size "$SCN/paper_circle.toml"
[ $RC -eq 2 ] && has "$ERR" "give one with --spec"
result "size of computed torque without --spec: exit 2 (the paper states none)" $?

# A folded limb (P = (0.3, 0.105, 0.127): limb 1's links aligned, |sin| = 0): a warning naming the
# limb, its number under singular_limbs, and no Gamma in the JSON (no null anywhere).
run kinematics 0.3 0.105 0.127 --json "$TMP/folded.json"
[ $RC -eq 0 ] && has "$TMP/err" "warning: limb 1: |sin(th_11 - th_12)| = 0 is below the singularity margin 0.01" &&
  ! grep -q null "$TMP/folded.json" &&
  json "$TMP/folded.json" "'Gamma' not in d and d['singular_limbs'] == [1] and d['singularity_margin'] == 0.01"
result "kinematics at a folded limb: warns, lists it, writes no null" $?
run kinematics 0.6 0.425 0.3 --json "$TMP/p1.json"
[ $RC -eq 0 ] && [ ! -s "$TMP/err" ] && json "$TMP/p1.json" "len(d['Gamma']) == 3 and d['singular_limbs'] == []"
result "kinematics at P1: no warning, Gamma written" $?
# A run that stops early: the samples it recorded of those planned, as the warning counts them.
run simulate "$SCN/paper_circle.toml" --set simulation.sample_rate=2 --set simulation.dt=0.5
has "$TMP/out" "1 of the 9 planned samples, status left_workspace" && has "$TMP/err" "only 9 planned samples"
result "a stopped run: '1 of the 9 planned samples', as its warning counts them" $?
# dt = 0.05 s at 20 Hz runs 'ok' with millimetres of integration error: the step-size guard.
run simulate "$SCN/paper_circle.toml" --set simulation.sample_rate=20 --set simulation.dt=0.05
[ $RC -eq 0 ] && has "$TMP/err" "warning: simulation.dt = 0.05 s integrates the loop with an error of about"
result "simulate at dt = 0.05 s: the step-size guard warns" $?
run simulate "$SCN/paper_circle.toml" --set simulation.duration=2
[ $RC -eq 0 ] && has "$TMP/err" "simulation.duration = 2 s ends the run before the circle trajectory does (at 4 s)"
result "a duration shorter than the trajectory warns" $?

cli_test_finish
