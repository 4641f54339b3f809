#!/usr/bin/env bash
# cpmsim excite end to end, kept short (3 harmonics, 5 s, few evaluations): the scenario it
# writes runs in cpmsim simulate, keeps the input's other tables, is the same bytes twice; the
# optimised condition number is no worse than the start's; the paper's circle (z constant) is
# rank deficient with the friction of z in its null space (z never moves: those columns are
# zero); bad options exit 2 naming the option.
set -euo pipefail
cli="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "excite_cli_test: $*" >&2; exit 1; }
input="$root/test/study/excitation_input.toml"
args=(--duration 5 --harmonics 3 --restarts 1 --max-evaluations 300)

"$cli" excite "$input" "${args[@]}" -o "$tmp/a.toml" --json "$tmp/a.json" > "$tmp/summary.txt"
"$cli" excite "$input" "${args[@]}" -o "$tmp/b.toml" --json "$tmp/b.json" > /dev/null
cmp -s "$tmp/a.toml" "$tmp/b.toml" || fail "two runs wrote different scenarios"
cmp -s "$tmp/a.json" "$tmp/b.json" || fail "two runs wrote different JSON"
grep -q "condition number, optimised" "$tmp/summary.txt" || fail "no condition number: $(cat "$tmp/summary.txt")"
grep -q '^type = "fourier"' "$tmp/a.toml" || fail "no fourier trajectory in the scenario"
grep -q '^m4 = 1.3' "$tmp/a.toml" || fail "the plant's table was not kept"
grep -q '^position_resolution = 1e-6' "$tmp/a.toml" || fail "the sensors' table was not kept"
if grep -q 'type = "circle"' "$tmp/a.toml"; then fail "the circle is still there"; fi
"$cli" simulate "$tmp/a.toml" --json "$tmp/run.json" --csv "$tmp/run.csv" > /dev/null
/usr/bin/python3 - "$tmp/a.json" "$tmp/run.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
run = json.load(open(sys.argv[2]))
assert j["schema"] == "cpmsim-excite/2", j["schema"]
opt, start, own = j["optimised"], j["start"], j["scenario_trajectory"]
assert opt["rank"] == 10, opt
assert opt["condition_number"] <= start["condition_number"], (opt, start)
# The circle keeps z constant: z's velocity is zero, so its viscous and Coulomb columns are zero
# and (its rows all at rest, left out) so is E's.
assert own["type"] == "circle"
assert own["rank"] < 10 and own["condition_number"] == "inf", own
for name in ("viscous_z", "coulomb_z", "E"):
    assert name in own["null_space"], own
every = j["scenario_trajectory_every_row"]
for name in ("viscous_z", "coulomb_z"):
    assert name in every["null_space"], every
# The run follows the 5 s motion to its end within the actuators' limit.
assert run["status"]["code"] == "ok", run["status"]
assert abs(j["duration"] - 5.0) < 1e-12
assert j["peak_force"] == max(j["peak_force_per_actuator"]) <= j["force_limit"] + 1e-9, j
assert j["min_singularity_measure"] >= j["singularity_bound"], j
PY
# The CSV is what identify reads.
"$cli" identify "$tmp/run.csv" --scenario "$tmp/a.toml" --zoh > /dev/null

expect_error() {  # text expected in the message, then the arguments
  local want="$1"
  shift
  set +e
  "$cli" excite "$@" 2> "$tmp/err.txt" > /dev/null
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "$*: exit $rc, expected 2"
  grep -qF -- "$want" "$tmp/err.txt" || fail "$*: expected '$want' in: $(cat "$tmp/err.txt")"
}
expect_error "--harmonics = 1" "$input" --duration 5 --harmonics 1
expect_error "--base-frequency = 0.3 Hz" "$input" --duration 5 --base-frequency 0.3
expect_error "--duration = -1 s" "$input" --duration -1
printf 'trajectory = { type = "circle" }\n' > "$tmp/inline.toml"
expect_error "inline.toml:1:14: trajectory: excite replaces a [trajectory] table" \
  "$tmp/inline.toml" --duration 5 --harmonics 2 --max-evaluations 10 --restarts 0 -o "$tmp/x.toml"
echo "excite_cli_test: ok"
