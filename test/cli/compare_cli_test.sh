#!/usr/bin/env bash
# cpmsim compare against other commands of the tool and against the trace: every law (the paper's
# four with and without compensation, adaptive, sliding_mode, anfis_pd with --anfis-model); its
# nominal rows are `simulate --set controller.type=...` (the metrics bit for bit; RMS force and
# chattering recomputed here from simulate's CSV), compensation of a model without friction
# changes nothing, its Monte Carlo runs are `montecarlo`'s (the same draws, common random
# numbers), and the bytes do not depend on --threads. Then bad input (exit 2), and
# --set controller.type away from a law with keys of its own (what compare relies on).
# Usage: compare_cli_test.sh CPMSIM SOURCE_DIR
set -euo pipefail
cli="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
root="$(cd "$2" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "compare_cli_test: $*" >&2; exit 1; }
py=/usr/bin/python3
# Under the sanitizers (test/CMakeLists.txt sets CPMSIM_TEST_INSTRUMENTED=1, a run is 10-15 times
# slower) the Monte Carlo comparisons run on the first second of the circle: the same code.
short=()
[ "${CPMSIM_TEST_INSTRUMENTED:-0}" = 1 ] && short=(--set simulation.duration=1)

sc="$root/scenarios/robot_payload_friction.toml"
model="$(cd "$root" && pwd)/test/anfis/model.json"
# Every law: the paper's four with and without compensation, adaptive, sliding_mode, and anfis_pd
# with the model given by --anfis-model (a path from the working directory).
(cd "$root" && "$cli" compare "$sc" --threads 1 --anfis-model test/anfis/model.json \
  --json "$tmp/c1.json" --csv "$tmp/c1.csv") > "$tmp/summary.txt"
"$cli" compare "$sc" --threads 2 --anfis-model "$model" --json "$tmp/c2.json" --csv "$tmp/c2.csv" > /dev/null
# The two name the model by other paths: their recorded commands differ, the rest is the same.
no_command() { grep -v '^  "command": ' "$1"; }
cmp -s <(no_command "$tmp/c1.json") <(no_command "$tmp/c2.json") || fail "JSON differs between 1 and 2 threads"
cmp -s "$tmp/c1.csv" "$tmp/c2.csv" || fail "CSV differs between 1 and 2 threads"
for c in computed_torque+fc adaptive sliding_mode anfis_pd; do
  grep -q "^$c " "$tmp/summary.txt" || fail "no $c row in the table"
done
# Without a model, all runs the others and says on stderr how to include anfis_pd.
"$cli" compare "$sc" --controllers all --threads 2 --json "$tmp/c3.json" > /dev/null 2> "$tmp/c3.err"
grep -q "anfis_pd left out.*--anfis-model FILE" "$tmp/c3.err" || fail "no note on anfis_pd: $(cat "$tmp/c3.err")"
for c in pd pd_gravity pd_feedforward computed_torque adaptive sliding_mode; do
  "$cli" simulate "$sc" --set "controller.type=$c" --json "$tmp/$c.json" --csv "$tmp/$c.csv" > /dev/null
done
"$cli" simulate "$sc" --set controller.type=anfis_pd --set "controller.anfis_model=\"$model\"" \
  --json "$tmp/anfis_pd.json" --csv "$tmp/anfis_pd.csv" > /dev/null
"$py" - "$tmp/c1.json" "$tmp" "$tmp/c3.json" <<'PY'
import csv, json, math, sys
j = json.load(open(sys.argv[1]))
assert j["schema"] == "cpmsim-compare/2", j["schema"]
rows = {r["controller"]: r for r in j["results"]}
assert list(rows) == ["pd", "pd+fc", "pd_gravity", "pd_gravity+fc", "pd_feedforward",
                      "pd_feedforward+fc", "computed_torque", "computed_torque+fc", "adaptive",
                      "sliding_mode", "anfis_pd"], list(rows)
assert j["controllers"] == ["pd", "pd_gravity", "pd_feedforward", "computed_torque", "adaptive",
                            "sliding_mode", "anfis_pd"], j["controllers"]
j3 = json.load(open(sys.argv[3]))
assert [r["controller"] for r in j3["results"]] == list(rows)[:-1], j3["results"]
settle = j["scenario"]["simulation"]["settle_time"]
for c in ["pd", "pd_gravity", "pd_feedforward", "computed_torque"]:
    # The model ([robot]) has no friction: compensating it adds nothing.
    for k in ["position_rsme", "max_position_error_after_settle", "chattering", "rms_force"]:
        assert rows[c + "+fc"][k] == rows[c][k], (c, k)
for c in ["adaptive", "sliding_mode"]:
    assert rows[c]["friction_compensation"] is False and "lambda" in rows[c], rows[c]
for c in ["pd", "pd_gravity", "pd_feedforward", "computed_torque", "adaptive", "sliding_mode",
          "anfis_pd"]:
    # The nominal row is `simulate --set controller.type=...`, bit for bit.
    sim = json.load(open(f"{sys.argv[2]}/{c}.json"))
    for k in ["position_rsme", "velocity_rsme", "max_position_error_after_settle", "peak_force",
              "saturated_fraction"]:
        assert rows[c][k] == sim["metrics"][k], (c, k, rows[c][k], sim["metrics"][k])
    # Each actuator's sizing figures: simulate's (with the per-period works).
    assert rows[c]["actuators"] == sim["metrics"]["actuators"], c
    # RMS force and chattering from the trace.
    t, F = [], []
    for r in csv.DictReader(open(f"{sys.argv[2]}/{c}.csv")):
        t.append(float(r["t"]))
        F.append([float(r["F_x"]), float(r["F_y"]), float(r["F_z"])])
    rms = math.sqrt(sum(f[0]**2 + f[1]**2 + f[2]**2 for f in F) / len(F))
    assert abs(rows[c]["rms_force"] - rms) <= 1e-12 * rms, (c, rows[c]["rms_force"], rms)
    idx = [k for k in range(len(t) - 1) if t[k] >= settle]
    tv = sum(abs(F[k + 1][i] - F[k][i]) for k in idx for i in range(3))
    chat = tv / (t[idx[-1] + 1] - t[idx[0]])
    assert abs(rows[c]["chattering"] - chat) <= 1e-9 * chat, (c, rows[c]["chattering"], chat)
PY

# Monte Carlo: run k of pd_gravity (the scenario's law, its gains) is montecarlo's run k.
mc="$root/scenarios/montecarlo_payload.toml"
"$cli" compare "$mc" "${short[@]}" --controllers pd_gravity,computed_torque --runs 3 --seed 5 --threads 1 \
  --json "$tmp/m1.json" --csv "$tmp/m1.csv" > /dev/null
"$cli" compare "$mc" "${short[@]}" --controllers pd_gravity,computed_torque --runs 3 --seed 5 --threads 2 \
  --json "$tmp/m2.json" --csv "$tmp/m2.csv" > /dev/null
cmp -s "$tmp/m1.json" "$tmp/m2.json" || fail "Monte Carlo JSON differs between 1 and 2 threads"
cmp -s "$tmp/m1.csv" "$tmp/m2.csv" || fail "Monte Carlo CSV differs between 1 and 2 threads"
"$cli" montecarlo "$mc" "${short[@]}" --runs 3 --seed 5 --json "$tmp/mc.json" > /dev/null
"$py" - "$tmp/m1.json" "$tmp/m1.csv" "$tmp/mc.json" <<'PY'
import csv, json, sys
j = json.load(open(sys.argv[1]))
mc = json.load(open(sys.argv[3]))["results"]
runs = [r for r in csv.DictReader(open(sys.argv[2])) if r["controller"] == "pd_gravity" and r["run"] != ""]
assert len(runs) == 3, runs
for r in runs:
    m = mc[int(r["run"])]
    for k in ["position_rsme", "max_position_error_after_settle", "peak_force"]:
        assert float(r[k]) == m[k], (k, r[k], m[k])
s = j["results"][0]["montecarlo"]
assert s["runs"] == 3 and s["metrics"]["position_rsme"]["n"] == s["ok"], s
vals = sorted(float(r["position_rsme"]) for r in runs if r["status"] == "ok")
assert s["metrics"]["position_rsme"]["p50"] == vals[1], (s, vals)
PY

# Bad input: exit 2, the message naming what is wrong.
expect_error() {  # text expected, then the arguments
  local want="$1"
  shift
  set +e
  "$cli" compare "$@" 2> "$tmp/err.txt" > /dev/null
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "compare $*: exit $rc, expected 2"
  grep -qF -- "$want" "$tmp/err.txt" || fail "compare $*: expected '$want' in: $(cat "$tmp/err.txt")"
}
expect_error "'pid' is not a compared law" "$sc" --controllers pd,pid
expect_error "'pd' is given twice" "$sc" --controllers pd,pd
expect_error "uncertainty" "$sc" --runs 2
expect_error "anfis_pd needs an ANFIS model" "$sc" --controllers pd,anfis_pd
expect_error "--anfis-model FILE" "$sc" --controllers anfis_pd
expect_error "no_such_model.json" "$sc" --controllers anfis_pd --anfis-model "$tmp/no_such_model.json"

# The adaptive and sliding-mode laws over drawn robots: the same bytes on 1 and 2 threads.
for t in 1 2; do
  "$cli" compare "$mc" "${short[@]}" --controllers adaptive,sliding_mode --runs 3 --seed 2 --threads $t \
    --json "$tmp/am$t.json" --csv "$tmp/am$t.csv" > /dev/null
done
cmp -s "$tmp/am1.json" "$tmp/am2.json" || fail "adaptive/sliding_mode Monte Carlo JSON differs between 1 and 2 threads"
cmp -s "$tmp/am1.csv" "$tmp/am2.csv" || fail "adaptive/sliding_mode Monte Carlo CSV differs between 1 and 2 threads"

# --set controller.type away from a law with keys of its own equals the file edited by hand: the
# sliding-mode scenario's rho, eta, phi (and its gains lambda, kd) dropped, a note says so.
sm="$root/scenarios/sliding_mode_payload.toml"
"$cli" simulate "$sm" --set controller.type=pd_gravity --json "$tmp/sm_set.json" > /dev/null 2> "$tmp/sm_set.err"
grep -q "controller.eta, phi and rho, settings of sliding_mode, are dropped" "$tmp/sm_set.err" \
  || fail "no note on the dropped keys: $(cat "$tmp/sm_set.err")"
grep -v -E '^(type|rho|eta|phi) *=' "$sm" | sed 's/^\[controller\]$/[controller]\ntype = "pd_gravity"/' > "$tmp/sm_edit.toml"
"$cli" simulate "$tmp/sm_edit.toml" --json "$tmp/sm_edit.json" > /dev/null
"$py" - "$tmp/sm_set.json" "$tmp/sm_edit.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["metrics"] == b["metrics"], (a["metrics"], b["metrics"])
assert a["scenario"]["controller"] == b["scenario"]["controller"], (a["scenario"]["controller"], b["scenario"]["controller"])
assert a["scenario"]["controller"]["type"] == "pd_gravity"
PY
# Per-law overrides: `--set LAW:KEY=VALUE` changes that law only, its row equal to simulate with
# the key set; LAW+fc that entry alone; a law not compared, or a key the law rejects, is exit 2
# naming it.
"$cli" compare "$sc" --controllers pd,computed_torque --set computed_torque:controller.kp=40000 \
  --set computed_torque:controller.kd=400 --set pd+fc:controller.kd=300 --json "$tmp/law.json" > /dev/null
"$cli" simulate "$sc" --set controller.type=computed_torque --set controller.kp=40000 \
  --set controller.kd=400 --json "$tmp/ct_law.json" > /dev/null
"$py" - "$tmp/law.json" "$tmp/ct_law.json" "$tmp/c1.json" <<'PY'
import json, sys
law, ct, base = (json.load(open(f)) for f in sys.argv[1:])
rows = {r["controller"]: r for r in law["results"]}
ref = {r["controller"]: r for r in base["results"]}
for name in ("computed_torque", "computed_torque+fc"):
    assert rows[name]["kp"] == [40000.0] * 3 and rows[name]["kd"] == [400.0] * 3, rows[name]
assert rows["computed_torque"]["position_rsme"] == ct["metrics"]["position_rsme"]
# pd keeps its own gains; pd+fc alone takes Kd = 300.
assert rows["pd"]["kd"] == ref["pd"]["kd"] and rows["pd"]["position_rsme"] == ref["pd"]["position_rsme"]
assert rows["pd+fc"]["kd"] == [300.0] * 3 and rows["pd+fc"]["kp"] == ref["pd+fc"]["kp"]
PY
expect_error "adaptive is not one of the compared laws" "$sc" --controllers pd --set adaptive:controller.kd=10
expect_error "--set adaptive:controller.kp=1" "$sc" --controllers adaptive --set adaptive:controller.kp=1

echo "compare_cli_test: ok"
