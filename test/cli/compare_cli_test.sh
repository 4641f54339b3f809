#!/usr/bin/env bash
# cpmsim compare against other commands of the tool and against the trace: its nominal rows are
# `simulate --set controller.type=...` (the metrics bit for bit; RMS force and chattering
# recomputed here from simulate's CSV), compensation of a model without friction changes nothing,
# its Monte Carlo runs are `montecarlo`'s (the same draws, common random numbers), and the bytes
# do not depend on --threads. Then bad input (exit 2).
# Usage: compare_cli_test.sh CPMSIM SOURCE_DIR
set -euo pipefail
cli="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "compare_cli_test: $*" >&2; exit 1; }
py=/usr/bin/python3
[ -x "$py" ] || py=python3

sc="$root/scenarios/robot_payload_friction.toml"
"$cli" compare "$sc" --threads 1 --json "$tmp/c1.json" --csv "$tmp/c1.csv" > "$tmp/summary.txt"
"$cli" compare "$sc" --threads 2 --json "$tmp/c2.json" --csv "$tmp/c2.csv" > /dev/null
cmp -s "$tmp/c1.json" "$tmp/c2.json" || fail "JSON differs between 1 and 2 threads"
cmp -s "$tmp/c1.csv" "$tmp/c2.csv" || fail "CSV differs between 1 and 2 threads"
grep -q "computed_torque+fc" "$tmp/summary.txt" || fail "no computed_torque+fc row in the table"
for c in pd pd_gravity pd_feedforward computed_torque; do
  "$cli" simulate "$sc" --set "controller.type=$c" --json "$tmp/$c.json" --csv "$tmp/$c.csv" > /dev/null
done
"$py" - "$tmp/c1.json" "$tmp" <<'PY'
import csv, json, math, sys
j = json.load(open(sys.argv[1]))
assert j["schema"] == "cpmsim-compare/1", j["schema"]
rows = {r["controller"]: r for r in j["results"]}
assert list(rows) == ["pd", "pd+fc", "pd_gravity", "pd_gravity+fc", "pd_feedforward",
                      "pd_feedforward+fc", "computed_torque", "computed_torque+fc"], list(rows)
settle = j["scenario"]["simulation"]["settle_time"]
for c in ["pd", "pd_gravity", "pd_feedforward", "computed_torque"]:
    sim = json.load(open(f"{sys.argv[2]}/{c}.json"))
    for k in ["position_rsme", "velocity_rsme", "max_position_error_after_settle", "peak_force",
              "saturated_fraction"]:
        assert rows[c][k] == sim["metrics"][k], (c, k, rows[c][k], sim["metrics"][k])
    # The model ([robot]) has no friction: compensating it adds nothing.
    for k in ["position_rsme", "max_position_error_after_settle", "chattering", "rms_force"]:
        assert rows[c + "+fc"][k] == rows[c][k], (c, k)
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
"$cli" compare "$mc" --controllers pd_gravity,computed_torque --runs 3 --seed 5 --threads 1 \
  --json "$tmp/m1.json" --csv "$tmp/m1.csv" > /dev/null
"$cli" compare "$mc" --controllers pd_gravity,computed_torque --runs 3 --seed 5 --threads 2 \
  --json "$tmp/m2.json" --csv "$tmp/m2.csv" > /dev/null
cmp -s "$tmp/m1.json" "$tmp/m2.json" || fail "Monte Carlo JSON differs between 1 and 2 threads"
cmp -s "$tmp/m1.csv" "$tmp/m2.csv" || fail "Monte Carlo CSV differs between 1 and 2 threads"
"$cli" montecarlo "$mc" --runs 3 --seed 5 --json "$tmp/mc.json" > /dev/null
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
echo "compare_cli_test: ok"
