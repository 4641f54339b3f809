#!/usr/bin/env bash
# The stability table of docs/design-questions.md: `cpmsim stability` (50 points, margins) on every shipped
# scenario: how the law reaches the plant, the largest spectral radius (sampled or held) or real
# part (continuous), the gain and delay margins and the verdict.
# Usage: stability-table.sh [CPMSIM]   (default build/cpmsim). Prints a Markdown table.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup stability-table.sh "${1:-}"
echo "| scenario | controller | loop | worst spectral radius or max Re(lambda) [1/s] | gain margin | delay margin [ms] | verdict |"
echo "| --- | --- | --- | ---: | ---: | ---: | --- |"
for f in "$root"/scenarios/*.toml; do
  name="$(basename "$f" .toml)"
  "$cli" stability "$f" --json "$tmp/$name.json" > /dev/null 2>&1 || true
  "$py" - "$tmp/$name.json" "$name" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
t = j["timing"]
loop = {"continuous": "continuous (RK4 stages)", "held": "held over dt",
        "sampled": "sampled %g Hz" % (1.0 / t["period"])}[t["kind"]]
if t["time_constant"] > 0:
    loop += ", lag %g ms" % (1e3 * t["time_constant"])
if t["delay"] > 0:
    loop += ", delay %g ms" % (1e3 * t["delay"])
if t["velocity"] == "difference":
    loop += ", difference velocity"
w = j["worst"]
score = ("%.6f" % w["spectral_radius"]) if w["spectral_radius"] is not None else ("%.2f" % w["max_real_part"])
g = j["gain_margin"]
d = j["delay_margin"]
print(f"| {sys.argv[2]} | {j['scenario']['controller']['type']} | {loop} | {score} | "
      f"{'> 1e6' if g is None else format(g, '.4g')} | "
      f"{'unbounded' if d is None else format(1e3 * d, '.3g')} | "
      f"{'stable' if j['stable'] else 'UNSTABLE'} |")
PY
done
