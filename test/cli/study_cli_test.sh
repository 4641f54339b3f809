#!/usr/bin/env bash
# End-to-end checks of the study commands (tune, feasibility, stability, postures): exit codes, the JSON
# keys the issue fixes, and the paper's gain rules. Run by ctest as:
#   bash study_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup study_cli_test "$@"

run tune "$SCN/paper_circle.toml" --controller pd --json "$TMP/tune.json"
result "tune pd exits 0" $RC
json "$TMP/tune.json" "all(k in d['results'][0] for k in ['controller','kp','kd','position_rsme','velocity_rsme','max_position_error_after_settle','peak_force','saturated_fraction','simulations'])"
result "tune JSON has controller, kp, kd, the metric keys and the simulation count" $?
# Section 5.3: Kd = floor(120 / (0.175 pi / 2)) = 436; Table 3's Kp = 12691, within 15%.
json "$TMP/tune.json" "d['results'][0]['kd'] == [436] * 3 and len(set(d['results'][0]['kp'])) == 1 and abs(d['results'][0]['kp'][0] / 12691 - 1) < 0.15 and d['results'][0]['max_position_error_after_settle'] < 3e-3"
result "tune pd: Kd = 436, Kp within 15% of 12691, spec met" $?

run tune "$SCN/paper_circle.toml" --controller pd --spec 1e-12
[ $RC -eq 4 ] && grep -q "no Kp up to" "$TMP/out"
result "an unmeetable spec gets exit 4 and says so" $?

run tune "$SCN/paper_circle.toml" --controller pid
[ $RC -eq 2 ] && grep -q -- "--controller pid" "$TMP/err"
result "unknown --controller: exit 2 naming it" $?

run tune "$SCN/paper_circle.toml" --objective fastest
[ $RC -eq 2 ] && grep -q -- "--objective fastest" "$TMP/err"
result "unknown --objective: exit 2 naming it" $?

run feasibility "$SCN/paper_circle.toml" --json "$TMP/feas.json"
result "feasibility exits 0" $RC
json "$TMP/feas.json" "d['feasible'] and d['max_speed_factor'] > 1 and len(d['peak_force_per_actuator']) == 3 and d['peak_force'] == max(d['peak_force_per_actuator']) and 0 < d['min_singularity_measure'] <= 1"
result "feasibility JSON: feasible, faster possible, peaks, margin" $?

# The reports below check labels, which any run length gives: under the sanitizers
# (INSTRUMENTED) the postures and the tuned runs are the first second of the circle.
SHORT=()
[ "$INSTRUMENTED" = 1 ] && SHORT=(--set simulation.duration=1)
run postures "$SCN/paper_circle.toml" "${SHORT[@]}" --json "$TMP/post.json"
result "postures exits 0" $RC
json "$TMP/post.json" "len(d['results']) == 8 and len({tuple(r['posture']) for r in d['results']}) == 8 and d['best'] is not None"
result "postures JSON: 8 distinct postures and a best one" $?

# Reports of the runs a study chose, side by side: the four tuned gains, the eight postures (the
# labels carry the gains and postures the JSON reports).
run tune "$SCN/paper_circle.toml" --controller all "${SHORT[@]}" --json "$TMP/tune_r.json" --report "$TMP/tune.html"
result "tune --report exits 0" $RC
"$PY" - "$TMP/tune.html" "$TMP/tune_r.json" <<'PY'
import json, sys
html = open(sys.argv[1]).read()
rows = json.load(open(sys.argv[2]))["results"]
for r in rows:
    label = "%s (Kp %s, Kd %s)" % (r["controller"], format(r["kp"][0], ".6g"), format(r["kd"][0], ".6g"))
    assert html.count('"label":"%s"' % label) == 1 or html.count(label) >= 1, label
PY
result "tune report: one run per tuned controller, labelled with its gains" $?
run postures "$SCN/paper_circle.toml" "${SHORT[@]}" --report "$TMP/post.html"
result "postures --report exits 0" $RC
"$PY" - "$TMP/post.html" "$TMP/post.json" <<'PY'
import json, sys
html = open(sys.argv[1]).read()
d = json.load(open(sys.argv[2]))
for r in d["results"]:
    p = r["posture"]
    assert "(%+d,%+d,%+d)" % tuple(p) in html, p
b = d["best"]
assert "(%+d,%+d,%+d) best" % tuple(b) in html
PY
result "postures report: the eight postures, the best one marked" $?
run postures "$SCN/paper_circle.toml" --report "$TMP/no_such_folder/post.html"
[ $RC -eq 2 ] && [ ! -e "$TMP/no_such_folder" ]
result "postures --report into a missing folder: exit 2 before the study" $?

run postures "$TMP/missing.toml"
[ $RC -eq 2 ]
result "postures on a missing file: exit 2" $?
# stability: the paper's computed torque on the exact model decouples into e'' + Kd e' + Kp e = 0,
# so its gain margin is RK4's real-axis limit -2.785293563 at dt for the fast root; the
# pick-and-place loop (lag, sampling, difference velocity) is stable with margins, and with the
# Kp = 436000 a tuner once returned it is not (exit 4).
run stability "$SCN/paper_circle.toml" --json "$TMP/stab.json"
result "stability exits 0 on the paper's scenario" $RC
json "$TMP/stab.json" "d['schema'] == 'cpmsim-stability/1' and d['stable'] and len(d['results']) == 50 and d['timing']['kind'] == 'continuous' and abs(d['results'][-1]['time'] - 4.0) < 1e-12"
result "stability JSON: schema, 50 points start to end, continuous" $?
json "$TMP/stab.json" "(lambda L: abs(d['gain_margin'] / (L * L / (101 * L - 2550.25)) - 1) < 2e-3)(2.785293563405282 / 1e-4)"
result "stability: the paper's gain margin is RK4's limit on e'' + Kd e' + Kp e" $?
run stability "$SCN/pick_and_place.toml" --json "$TMP/pp.json"
result "stability exits 0 on the pick-and-place loop" $RC
json "$TMP/pp.json" "d['timing']['kind'] == 'sampled' and d['timing']['time_constant'] == 0.002 and d['gain_margin'] > 2 and d['delay_margin'] > 0.002 and d['worst']['spectral_radius'] < 1"
result "stability JSON: sampled with lag, margins above 2 and 2 periods" $?
run stability "$SCN/pick_and_place.toml" --set controller.kp=436000 --json "$TMP/pp_bad.json"
[ $RC -eq 4 ] && has "$OUT" "UNSTABLE" && json "$TMP/pp_bad.json" "not d['stable'] and d['gain_margin'] < 1 and d['delay_margin'] == 0"
result "stability: Kp = 436000 on pick-and-place is unstable, exit 4" $?
run stability "$SCN/paper_circle.toml" --points 0
[ $RC -eq 2 ] && has "$ERR" "--points"
result "stability --points 0: exit 2 naming it" $?
run stability "$SCN/paper_circle.toml" --no-margins --points 3 --json "$TMP/stab3.json"
[ $RC -eq 0 ] && json "$TMP/stab3.json" "len(d['results']) == 3 and 'gain_margin' not in d"
result "stability --no-margins: no margins in the JSON" $?
# tune on the pick-and-place loop: every law's gains within the margins (GM >= 2, DM >= 2
# periods), the adaptive law tuned (by the rsme objective); a spec nothing within the margins
# meets is exit 4, naming it.
run tune "$SCN/pick_and_place.toml" --controller computed_torque --json "$TMP/pp_tune.json"
[ $RC -eq 0 ] && json "$TMP/pp_tune.json" "all(r['ok'] and r['margins_ok'] and r['gain_margin'] >= 2 and r['delay_margin'] >= 0.002 for r in d['results'])"
result "tune pick-and-place: gains within the margins" $?
# These two also stand for tuning_test under the sanitizers, which a CI run leaves out there
# (test/unit/CMakeLists.txt, CPMSIM_SANITIZE_HEAVY_TESTS): the adaptive law's rsme search and a
# spec nothing meets.
run tune "$SCN/pick_and_place.toml" --controller adaptive --tolerance 0.01 --json "$TMP/pp_ad.json"
[ $RC -eq 0 ] && json "$TMP/pp_ad.json" "d['results'][0]['objective'] == 'rsme' and d['results'][0]['lambda'] > 0 and d['results'][0]['margins_ok']"
result "tune --controller adaptive: tuned by the rsme objective, within the margins" $?
run tune "$SCN/pick_and_place.toml" --controller computed_torque --spec 1e-7 --json "$TMP/pp_spec.json"
[ $RC -eq 4 ] && has "$OUT" "the spec is NOT met" && json "$TMP/pp_spec.json" "not d['results'][0]['ok']"
result "tune --spec nothing meets: exit 4, saying so" $?
run tune "$SCN/pick_and_place.toml" --min-gain-margin 0.5
[ $RC -eq 2 ] && has "$ERR" "--min-gain-margin"
result "tune --min-gain-margin 0.5: exit 2 naming it" $?

cli_test_finish
