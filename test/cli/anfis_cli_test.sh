#!/usr/bin/env bash
# cpmsim train-anfis end to end: simulate test/anfis/train.toml (a spline on a plant with a 1.3 kg
# tool and friction), train the feedforward (few epochs), evaluate it along the paper's circle,
# run the circle under anfis_pd and under PD with the same gains (the scenario's relative model
# path), and check that anfis_pd tracks better; then bad input (exit 2, naming the file or key).
set -euo pipefail
cli="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "anfis_cli_test: $*" >&2; exit 1; }

"$cli" simulate "$root/test/anfis/train.toml" --csv "$tmp/train.csv" > /dev/null
"$cli" train-anfis "$tmp/train.csv" -o "$tmp/model.json" --epochs 8 --json "$tmp/train.json" \
  --evaluate "$root/test/anfis/circle_pd.toml" > "$tmp/summary.txt"
grep -q "validation" "$tmp/summary.txt" || fail "no validation RMS in the summary"
grep -q "ANFIS - plant" "$tmp/summary.txt" || fail "no feedforward error in the summary"
cp "$root/test/anfis/circle_anfis.toml" "$tmp/circle_anfis.toml"  # anfis_model = "model.json"
"$cli" simulate "$tmp/circle_anfis.toml" --json "$tmp/anfis.json" > /dev/null
"$cli" simulate "$root/test/anfis/circle_pd.toml" --json "$tmp/pd.json" > /dev/null
# The committed model (test/anfis/model.json, the defaults on the same data) loads and runs.
"$cli" simulate "$root/test/anfis/circle_anfis.toml" --json "$tmp/committed.json" > /dev/null
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
m = json.load(open(d + "/model.json"))
assert m["schema"] == "cpmsim-anfis/1", m["schema"]
assert m["inputs"] == "positions" and len(m["joints"]) == 3
for j in m["joints"]:
    assert [i["name"] for i in j["inputs"]][:3] == ["x", "y", "z"]
    # The defaults: 2 memberships on x, y, z and on q_i': 16 rules of 5 coefficients and a constant.
    assert len(j["consequents"]) == 16 and all(len(r) == 6 for r in j["consequents"])
t = json.load(open(d + "/train.json"))
assert t["schema"] == "cpmsim-train-anfis/1"
e = t["evaluations"][0]
# Learnt from the real plant's data, the feedforward is closer to the plant's force along the
# circle than the nominal model (no tool, no friction) on every joint.
for err, nominal in zip(e["anfis_error_rms"], e["nominal_error_rms"]):
    assert err < 0.5 * nominal, (err, nominal)
p = json.load(open(d + "/pd.json"))["metrics"]
for run in ("anfis", "committed"):
    a = json.load(open(d + "/" + run + ".json"))["metrics"]
    # anfis_pd beats PD alone (same gains, same plant) on both measures of the paper.
    assert a["max_position_error_after_settle"] < p["max_position_error_after_settle"] / 2, (run, a, p)
    assert a["position_rsme"] < p["position_rsme"] / 2, (run, a, p)
PY

expect_error() {  # text expected in the message, then the command's arguments
  local want="$1"
  shift
  set +e
  "$cli" "$@" 2> "$tmp/err.txt" > /dev/null
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "$*: exit $rc, expected 2"
  grep -qF -- "$want" "$tmp/err.txt" || fail "$*: expected '$want' in: $(cat "$tmp/err.txt")"
}
expect_error "none.csv: cannot read the file" train-anfis "$tmp/none.csv" -o "$tmp/m.json"
expect_error "--membership = 0" train-anfis "$tmp/train.csv" -o "$tmp/m.json" --membership 0
expect_error "--holdout = 1.5" train-anfis "$tmp/train.csv" -o "$tmp/m.json" --holdout 1.5
expect_error "--inputs = all" train-anfis "$tmp/train.csv" -o "$tmp/m.json" --inputs all
printf '[controller]\ntype = "anfis_pd"\nanfis_model = "nope.json"\n' > "$tmp/nope.toml"
expect_error "nope.toml:3:15: controller.anfis_model" simulate "$tmp/nope.toml"
expect_error "nope.json: cannot read the ANFIS model file" simulate "$tmp/nope.toml"
printf '[controller]\ntype = "anfis_pd"\n' > "$tmp/nomodel.toml"
expect_error "controller.anfis_model" simulate "$tmp/nomodel.toml"
echo '{"schema": "cpmsim-anfis/1", "inputs": "joint", "joints": []}' > "$tmp/bad.json"
printf '[controller]\ntype = "anfis_pd"\nanfis_model = "bad.json"\n' > "$tmp/bad.toml"
expect_error "bad.json: joints: expected an array of 3 networks" simulate "$tmp/bad.toml"
echo "anfis_cli_test: ok"
