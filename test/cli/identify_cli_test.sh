#!/usr/bin/env bash
# cpmsim identify end to end: simulate test/identification/experiment.toml (a plant with a 1.3 kg tool
# and friction), identify from the CSV's positions and forces, and compare with the plant's true
# A, B, C, E (from its masses, PAPER-NOTES' formulas) and friction; then bad CSVs (exit 2, the
# message names the file and line).
set -euo pipefail
cli="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "identify_cli_test: $*" >&2; exit 1; }

"$cli" simulate "$root/test/identification/experiment.toml" --csv "$tmp/run.csv" > /dev/null
"$cli" identify "$tmp/run.csv" --scenario "$root/test/identification/experiment.toml" \
  --json "$tmp/id.json" --zoh > "$tmp/summary.txt"
grep -q "condition number" "$tmp/summary.txt" || fail "no condition number in the summary"
grep -q "cross-validation" "$tmp/summary.txt" || fail "no cross-validation in the summary"
/usr/bin/python3 - "$tmp/id.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["schema"] == "cpmsim-identify/1", j["schema"]
# The plant: Tables 1-2 with m4 = 1.3 kg, g = 9.81 along z; friction of the scenario.
m1, m2, m3, m4, L1, g = 1.892994, 0.695528, 0.2, 1.3, 0.5, 9.81
truth = {"A": (m1 + 2 * m2 + m3 + m4) / 2, "B": (m1 / 6 + m2 / 4) * L1**2,
         "C": (m1 + m2) * g * L1 / 2, "E": (m1 + 2 * m2 + m3 + m4) * g,
         "viscous": [10, 10, 12], "coulomb": [3, 3, 4]}
p, s = j["parameters"], j["std"]
for k, t in truth.items():
    est, sd = p[k], s[k]
    if not isinstance(t, list):
        t, est, sd = [t], [est], [sd]
    for a, b, c in zip(t, est, sd):
        # Noise-free data: the estimate is within 1e-3 of the truth (the model's own error).
        assert abs(b - a) <= 1e-3 * abs(a) + 3 * c, (k, a, b, c)
assert j["condition_number"] > 1
assert j["warnings"] == []
PY

# --scenario-out: the scenario with the identified model. Read back by cpmsim, its [robot] is the
# identify JSON's parameters bit for bit (the friction floored at 0), friction compensation is
# on, and everything else (the plant, the motion, the gains, the sampling) is the scenario's.
"$cli" identify "$tmp/run.csv" --scenario "$root/test/identification/experiment.toml" --zoh \
  --scenario-out "$tmp/identified.toml" > /dev/null
grep -q "^# Written by cpmsim identify" "$tmp/identified.toml" || fail "no header in the scenario"
"$cli" simulate "$tmp/identified.toml" --json "$tmp/identified_sim.json" > /dev/null
"$cli" simulate "$root/test/identification/experiment.toml" --json "$tmp/original_sim.json" > /dev/null
/usr/bin/python3 - "$tmp/id.json" "$tmp/identified_sim.json" "$tmp/original_sim.json" <<'PY'
import json, sys
ident = json.load(open(sys.argv[1]))["parameters"]
new = json.load(open(sys.argv[2]))["scenario"]
old = json.load(open(sys.argv[3]))["scenario"]
r = new["robot"]
for k in "ABCE":
    assert r[k] == ident[k], (k, r[k], ident[k])
for k in ("viscous", "coulomb"):
    assert r[k] == [max(0.0, v) for v in ident[k]], (k, r[k], ident[k])
assert "m1" not in r, r
for k in ("L", "L1", "L2", "D", "gravity", "posture"):
    assert r[k] == old["robot"][k], k
assert new["controller"]["friction_compensation"] is True
for k in ("type", "kp", "kd"):
    assert new["controller"][k] == old["controller"][k], k
assert new["plant"] == old["plant"], (new["plant"], old["plant"])
for section in ("trajectory", "simulation", "sensors", "actuators"):
    assert new[section] == old[section], section
PY
# The same model through the loop: the written file runs (the 8 s experiment, now with the
# identified model and friction compensation) and is reproduced by writing it again.
"$cli" identify "$tmp/run.csv" --scenario "$root/test/identification/experiment.toml" --zoh \
  --scenario-out "$tmp/identified2.toml" > /dev/null
cmp -s "$tmp/identified.toml" "$tmp/identified2.toml" || fail "--scenario-out is not reproducible"
set +e
"$cli" identify "$tmp/run.csv" --scenario-out "$tmp/no/such/dir/x.toml" 2> "$tmp/err.txt" > /dev/null
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "--scenario-out into a missing folder: exit $rc, expected 2"

# Bad CSVs: exit 2, naming the file, the line and the column.
expect_error() {  # file, text expected in the message
  set +e
  "$cli" identify "$1" 2> "$tmp/err.txt" > /dev/null
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "$1: exit $rc, expected 2"
  grep -qF "$2" "$tmp/err.txt" || fail "$1: expected '$2' in: $(cat "$tmp/err.txt")"
}
printf 't,x,y,F_x,F_y,F_z\n0,1,2,3,4,5\n' > "$tmp/missing.csv"
expect_error "$tmp/missing.csv" "missing.csv:1: the header has no column 'z'"
printf 't,x,y,z,F_x,F_y,F_z\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n0.003,0,0,0,0,0,0\n' > "$tmp/gap.csv"
expect_error "$tmp/gap.csv" "gap.csv:4:1: t = 0.003: a step of 0.002 s"
printf 't,x,y,z,F_x,F_y,F_z\n0,0,0,0,0,0,0\n0.001,0,x1,0,0,0,0\n' > "$tmp/text.csv"
expect_error "$tmp/text.csv" "text.csv:3:9: column 'y' = 'x1'"
expect_error "$tmp/none.csv" "none.csv: cannot read the file"
echo "identify_cli_test: ok"
