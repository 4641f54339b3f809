#!/usr/bin/env bash
# The controller comparison of docs/controllers.md: every law of `cpmsim compare` (the paper's four,
# each without and with friction compensation, adaptive, sliding_mode, anfis_pd with the committed
# ANFIS model test/anfis/model.json) on
#   (a) scenarios/compare_exact.toml: the exact model (plant = model),
#   (b) scenarios/compare_payload.toml: a 1.3 kg tool and slider friction the model does not know,
#   (c) scenarios/compare_montecarlo.toml --runs 100 --seed 1: 100 robots drawn around (b),
# all on the paper's circle (10 s) with sampled 1 kHz control, 1 um encoders and velocities by
# backward difference. Prints three Markdown tables from `cpmsim compare --json`.
# Usage: compare-table.sh [CPMSIM] [OUT_DIR]   (default build/cpmsim; OUT_DIR keeps the JSON files)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
table_script_setup compare-table.sh "${1:-}" "${2:-}"
model="$root/test/anfis/model.json"
"$cli" compare "$root/scenarios/compare_exact.toml" --anfis-model "$model" --json "$tmp/a.json" > /dev/null
"$cli" compare "$root/scenarios/compare_payload.toml" --anfis-model "$model" --json "$tmp/b.json" > /dev/null
"$cli" compare "$root/scenarios/compare_montecarlo.toml" --anfis-model "$model" --runs 100 --seed 1 \
  --json "$tmp/c.json" > /dev/null
"$py" - "$tmp/a.json" "$tmp/b.json" "$tmp/c.json" <<'PY'
import json, sys
a, b, c = (json.load(open(f)) for f in sys.argv[1:])
settle = a["scenario"]["simulation"]["settle_time"]

def nominal(j, title):
    print(f"**{title}**")
    print()
    print(f"| law | position RSME [mm] | max error after {settle:g} s [mm] | peak force [N] | "
          "RMS force [N] | saturated [%] | chattering [N/s] | status |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for r in j["results"]:
        print(f"| {r['controller']} | {1e3 * r['position_rsme']:.4f} | "
              f"{1e3 * r['max_position_error_after_settle']:.4f} | {r['peak_force']:.2f} | "
              f"{r['rms_force']:.2f} | {100 * r['saturated_fraction']:.2f} | {r['chattering']:.1f} | "
              f"{r['status']} |")
    print()

nominal(a, "(a) the exact model")
nominal(b, "(b) a 1.3 kg tool and slider friction")
print(f"**(c) {c['runs']} robots drawn around (b) (seed {c['seed']}): mean and 95th percentile "
      "over the runs that ended ok**")
print()
print("| law | ok | RSME [mm] mean | p95 | max error [mm] mean | p95 | peak force [N] mean | p95 | "
      "RMS force [N] mean | p95 | saturated [%] mean | p95 | chattering [N/s] mean | p95 |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
for r in c["results"]:
    s = r["montecarlo"]
    m = s["metrics"]
    def pair(k, scale, digits):
        return f"{scale * m[k]['mean']:.{digits}f} | {scale * m[k]['p95']:.{digits}f}"
    print(f"| {r['controller']} | {s['ok']} | {pair('position_rsme', 1e3, 4)} | "
          f"{pair('max_position_error_after_settle', 1e3, 4)} | {pair('peak_force', 1, 2)} | "
          f"{pair('rms_force', 1, 2)} | {pair('saturated_fraction', 100, 2)} | "
          f"{pair('chattering', 1, 1)} |")
PY
