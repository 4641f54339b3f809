#!/usr/bin/env bash
# End-to-end checks of --set, sweep, merge, --shard, --resume and montecarlo, each against an
# independent oracle: the file edited by hand, table3's JSON, the same study on other threads,
# shards, statistics recomputed here in Python. Run by ctest as:
#   bash sweep_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup sweep_cli_test "$@"

# --- --set ------------------------------------------------------------------------------------
run simulate "$SCN/paper_circle.toml" --set robot.m4=-1
[ $RC -eq 2 ] && grep -q -- "--set robot.m4=-1: robot.m4 = -1: must be" "$TMP/err"
result "--set robot.m4=-1: exit 2, the message names the --set and the key" $?
run simulate "$SCN/paper_circle.toml" --set robot.mass=1
[ $RC -eq 2 ] && grep -q -- "--set robot.mass=1: unknown key 'robot.mass'" "$TMP/err"
result "--set of an unknown key: exit 2 naming it and the --set" $?
run simulate "$SCN/paper_circle.toml" --set robot.m4
[ $RC -eq 2 ] && grep -q -- "expected KEY=VALUE" "$TMP/err"
result "--set without '=': exit 2" $?
run simulate "$SCN/paper_circle.toml" --set robot.m4.x=1
[ $RC -eq 2 ] && grep -q -- "--set robot.m4.x=1: robot.m4 is a value, not a table" "$TMP/err"
result "--set through a value: exit 2" $?
run simulate "$SCN/paper_circle.toml" --set trajectory.radius=5
[ $RC -eq 2 ] && grep -q -- "--set trajectory.radius=5" "$TMP/err"
result "--set making the trajectory unreachable: exit 2 located at the --set" $?

# An override equals editing the file: same outputs byte for byte (same file name, two folders).
mkdir -p "$TMP/a" "$TMP/b"
cp "$SCN/paper_circle.toml" "$TMP/a/s.toml"
sed -e 's/^m4 = 0.3 /m4 = 1.3 /' -e 's/^radius = 0.175 /radius = 0.15 /' "$SCN/paper_circle.toml" >"$TMP/b/s.toml"
grep -q "^m4 = 1.3" "$TMP/b/s.toml" && grep -q "^radius = 0.15" "$TMP/b/s.toml"
result "the edited copy has m4 = 1.3 and radius = 0.15" $?
(cd "$TMP/a" && "$BIN" simulate s.toml --set robot.m4=1.3 --set trajectory.radius=0.15 --json set.json --csv set.csv >/dev/null 2>"$TMP/err")
(cd "$TMP/b" && "$BIN" simulate s.toml --json edit.json --csv edit.csv >/dev/null 2>>"$TMP/err")
# The JSON files differ in their recorded command only (the --set options are in one of them).
no_command() { grep -v '^  "command": ' "$1"; }
cmp -s <(no_command "$TMP/a/set.json") <(no_command "$TMP/b/edit.json") && cmp -s "$TMP/a/set.csv" "$TMP/b/edit.csv" &&
  grep -q '^  "command": "cpmsim simulate s.toml --set robot.m4=1.3 --set trajectory.radius=0.15",$' "$TMP/a/set.json"
result "simulate --set robot.m4=1.3 --set trajectory.radius=0.15 = the edited file, byte for byte (but the command)" $?
(cd "$TMP/a" && "$BIN" feasibility s.toml --set robot.m4=1.3 --set trajectory.radius=0.15 --json fs.json >/dev/null 2>"$TMP/err")
(cd "$TMP/b" && "$BIN" feasibility s.toml --json fe.json >/dev/null 2>>"$TMP/err")
cmp -s <(no_command "$TMP/a/fs.json") <(no_command "$TMP/b/fe.json")
result "feasibility --set = the edited file, byte for byte (but the command)" $?
# An array value with commas is one value; a bare word is a string.
run simulate "$SCN/paper_circle.toml" --set 'simulation.initial_position=[0.6,0.425,0.3]' --set controller.type=pd --json "$TMP/arr.json"
[ $RC -eq 0 ] && "$PY" -c "
import json; d=json.load(open('$TMP/arr.json'))['scenario']
assert d['simulation']['initial_position'] == [0.6, 0.425, 0.3]
assert d['controller']['type'] == 'pd' and d['controller']['kp'] == [12691.0]*3, d['controller']" 2>>"$TMP/err"
result "--set of an array and of a bare string; pd takes Table 3's gains, not the file's" $?
grep -q "not carried over to pd" "$TMP/err"
result "a note says the file's computed-torque gains are not carried over to pd" $?

# --- sweep ------------------------------------------------------------------------------------
# 20 jobs: the four laws of Table 3 at five tool masses. Under the sanitizers (INSTRUMENTED) on the
# first second of the circle, and without the comparison with table3 (the 4 s runs), which the
# Release run makes.
SW=(--set controller.type=pd,pd_gravity,pd_feedforward,computed_torque --range robot.m4=0.3:2.3:5)
[ "$INSTRUMENTED" = 1 ] && SW+=(--set simulation.duration=1)
run sweep "$SCN/paper_circle.toml" "${SW[@]}" --csv "$TMP/s1.csv" --json "$TMP/s1.json" --threads 1
result "sweep on 1 thread exits 0" $RC
[ "$INSTRUMENTED" = 1 ] || "$BIN" table3 --json "$TMP/t3.json" >/dev/null 2>&1
"$PY" - "$TMP/s1.csv" "$TMP/t3.json" "$INSTRUMENTED" <<'PY' 2>>"$TMP/err"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
t3 = [] if sys.argv[3] == "1" else json.load(open(sys.argv[2]))["results"]
assert len(rows) == 20, len(rows)
assert [r["job"] for r in rows] == [str(i) for i in range(20)]
assert [float(r["robot.m4"]) for r in rows[::4]] == [0.3, 0.8, 1.3, 1.8, 2.3]
for r, t in zip(rows[:4], t3):
    assert r["controller.type"] == t["controller"] and r["robot.m4"] == "0.3", (r, t["controller"])
    for k in ["position_rsme", "velocity_rsme", "max_position_error_after_settle", "peak_force", "saturated_fraction"]:
        assert float(r[k]) == t[k], (k, r[k], t[k])
    # Each actuator's sizing figures over the run: columns <axis>.<figure>, table3's metrics.
    for a in "xyz":
        for k in ["peak_force", "rms_force", "peak_requested_force", "rms_requested_force",
                  "peak_speed", "peak_power", "positive_work", "net_work"]:
            assert float(r[a + "." + k]) == t["actuators"][a][k], (a, k, r[a + "." + k])
# a heavier tool: every law's position RSME grows with m4 on this path
for c in range(4):
    e = [float(rows[c + 4 * i]["position_rsme"]) for i in range(5)]
    assert e == sorted(e), e
PY
result "sweep: 20 rows in job order, the first varying fastest; the first four = table3's JSON" $?
run sweep "$SCN/paper_circle.toml" "${SW[@]}" --csv "$TMP/s2.csv" --json "$TMP/s2.json" --threads 2
cmp -s "$TMP/s1.csv" "$TMP/s2.csv" && cmp -s "$TMP/s1.json" "$TMP/s2.json"
result "sweep: the same bytes on 1 and 2 threads" $?
for i in 0 1 2; do
  "$BIN" sweep "$SCN/paper_circle.toml" "${SW[@]}" --csv "$TMP/sh$i.csv" --json "$TMP/sh$i.json" --shard $i/3 --threads 1 >/dev/null 2>"$TMP/err"
done
"$PY" -c "
import csv; n=[len(list(csv.DictReader(open('$TMP/sh%d.csv' % i)))) for i in range(3)]; assert n == [7, 7, 6], n" 2>>"$TMP/err"
result "--shard I/3: jobs with index mod 3 = I (7, 7, 6 rows)" $?
"$BIN" merge "$TMP/sh2.csv" "$TMP/sh0.csv" "$TMP/sh1.csv" -o "$TMP/m.csv" >/dev/null 2>"$TMP/err" &&
  "$BIN" merge "$TMP/sh1.json" "$TMP/sh2.json" "$TMP/sh0.json" -o "$TMP/m.json" >/dev/null 2>>"$TMP/err"
cmp -s "$TMP/m.csv" "$TMP/s1.csv" && cmp -s "$TMP/m.json" "$TMP/s1.json"
result "merge of three shards (any order) = the file of one process (CSV and JSON)" $?
run merge "$TMP/sh0.csv" "$TMP/sh1.csv" -o "$TMP/part.csv"
[ $RC -eq 0 ] && grep -q "jobs are in none of the files" "$TMP/err"
result "merge of an incomplete set warns about the missing jobs" $?
run merge "$TMP/sh0.csv" "$TMP/mc_none.csv" -o "$TMP/x.csv"
[ $RC -eq 2 ]
result "merge of a missing file: exit 2" $?

# Values with commas inside arrays: split at top-level commas only.
run sweep "$SCN/paper_circle.toml" --set 'controller.kd=[90,90,90],[101,101,101]' --set controller.kp=2550.25 --csv "$TMP/arr.csv"
[ $RC -eq 0 ] && "$PY" -c "
import csv; r=list(csv.DictReader(open('$TMP/arr.csv')))
assert [x['controller.kd'] for x in r] == ['[90,90,90]', '[101,101,101]'], r
assert r[0]['position_rsme'] != r[1]['position_rsme']" 2>>"$TMP/err"
result "sweep of array values: [90,90,90],[101,101,101] is two values" $?
run sweep "$SCN/paper_circle.toml" --range robot.m4=1:-1:3
[ $RC -eq 2 ] && grep -q -- "--range robot.m4=0.0: robot.m4 = 0.0: must be" "$TMP/err"
result "sweep with an invalid value: exit 2 naming the --range and the key" $?
run sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:1:x
[ $RC -eq 2 ] && grep -q "START:STOP:N" "$TMP/err"
result "malformed --range: exit 2" $?

# Resume: a file with some rows (as a stopped study leaves it) goes on to the complete file.
head -1 "$TMP/s1.csv" >"$TMP/r.csv"; sed -n '2,6p;12,14p' "$TMP/s1.csv" >>"$TMP/r.csv"
run sweep "$SCN/paper_circle.toml" "${SW[@]}" --resume "$TMP/r.csv" --csv "$TMP/r.csv"
[ $RC -eq 0 ] && cmp -s "$TMP/r.csv" "$TMP/s1.csv" && grep -q "running 12 on" "$TMP/out"
result "--resume keeps 8 rows, runs the other 12, writes the complete file" $?
run sweep "$SCN/paper_circle.toml" --set controller.type=pd,pd_gravity --resume "$TMP/s1.csv" --csv "$TMP/x.csv"
[ $RC -eq 2 ] && grep -q "another study" "$TMP/err"
result "--resume with a file of another study: exit 2" $?
# Ctrl-C: the finished rows are written, exit 130; resuming ends with the uninterrupted file.
# 300 jobs of about 12 ms on one thread: 3.6 s, interrupted 1 s after the jobs start (the line
# "running ..."; planning reads every job's scenario first). In an instrumented build
# (CPMSIM_TEST_INSTRUMENTED=1, set by test/CMakeLists.txt) a job takes 10-15 times as long, and
# 30 jobs are as long a run. The interrupted run goes one job at a time (--lanes 1: in lanes of 8
# the 30 instrumented jobs could end within that second); the reference and the resumed run use
# the lanes, so the bytes also match across the widths.
N=300
[ "$INSTRUMENTED" = 1 ] && N=30
"$BIN" sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:$N --threads 2 --csv "$TMP/full.csv" >/dev/null 2>&1
"$BIN" sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:$N --threads 1 --lanes 1 --csv "$TMP/int.csv" 2>"$TMP/err" >"$TMP/int.out" &
pid=$!
for _ in $(seq 600); do grep -q "running" "$TMP/int.out" "$TMP/err" 2>/dev/null && break; sleep 0.1; done
sleep 1
kill -INT $pid; wait $pid; rc=$?
rows=$(($(wc -l <"$TMP/int.csv") - 1))
[ $rc -eq 130 ] && [ "$rows" -gt 0 ] && [ "$rows" -lt $N ]
result "an interrupted sweep exits 130 with its finished rows ($rows of $N)" $?
run sweep "$SCN/paper_circle.toml" --range robot.m4=0.3:2.3:$N --threads 2 --resume "$TMP/int.csv" --csv "$TMP/int.csv"
[ $RC -eq 0 ] && cmp -s "$TMP/int.csv" "$TMP/full.csv"
result "resumed after Ctrl-C: the same file as the uninterrupted run" $?

# --- montecarlo -------------------------------------------------------------------------------
# The real robot's tool and sliders spread, the controller's model the paper's ([robot]); and a
# model that follows the draws (robot.*), on which computed torque is exact.
MC="$TMP/mc_plant.toml"
# Two seconds of the circle (half of it): the statistics, draws and bytes checked here do not
# need the whole run, and the test runs under the sanitizers too.
MC_DURATION=2.0
[ "$INSTRUMENTED" = 1 ] && MC_DURATION=1.0  # the rank correlation below is 0.99 either way
printf '[controller]\ntype = "pd_gravity"\n[simulation]\nduration = %s\n[uncertainty]\n"plant.m4" = {truncated_normal = [0.8, 0.4, 0.05, 2.0]}\n"plant.m3" = {uniform = [0.15, 0.25]}\n' "$MC_DURATION" >"$MC"
MC_MODEL="$TMP/mc_model.toml"
sed 's/"plant\./"robot./' "$MC" >"$MC_MODEL"
run montecarlo "$SCN/montecarlo_payload.toml" --runs 4 --seed 1 --csv "$TMP/mc_example.csv"
[ $RC -eq 0 ] && head -1 "$TMP/mc_example.csv" | grep -q "plant.friction.coulomb"
result "montecarlo of scenarios/montecarlo_payload.toml (the real robot's keys drawn)" $?
run montecarlo "$MC" --runs 40 --seed 3 --threads 1 --json "$TMP/mc1.json" --csv "$TMP/mc1.csv"
result "montecarlo exits 0" $RC
"$BIN" montecarlo "$MC" --runs 40 --seed 3 --threads 2 --json "$TMP/mc2.json" --csv "$TMP/mc2.csv" >/dev/null 2>&1
cmp -s "$TMP/mc1.json" "$TMP/mc2.json" && cmp -s "$TMP/mc1.csv" "$TMP/mc2.csv"
result "montecarlo: the same bytes on 1 and 2 threads" $?
"$BIN" montecarlo "$MC" --runs 40 --seed 4 --threads 2 --csv "$TMP/mc4.csv" >/dev/null 2>&1
! cmp -s "$TMP/mc1.csv" "$TMP/mc4.csv"
result "montecarlo: another seed, other draws" $?
"$BIN" montecarlo "$MC" --runs 20 --seed 3 --threads 2 --csv "$TMP/mc20.csv" >/dev/null 2>&1
[ "$(head -21 "$TMP/mc1.csv")" = "$(cat "$TMP/mc20.csv")" ]
result "montecarlo: run k draws the same values whatever the number of runs" $?
"$PY" - "$TMP/mc1.json" "$TMP/mc1.csv" "$MC" <<'PY' 2>>"$TMP/err"
import csv, json, math, sys
d = json.load(open(sys.argv[1])); rows = list(csv.DictReader(open(sys.argv[2])))
s = d["summary"]
assert len(rows) == 40 and s["runs"] == 40
m4 = [float(r["plant.m4"]) for r in rows]; m3 = [float(r["plant.m3"]) for r in rows]
assert all(0.05 <= x <= 2.0 for x in m4) and all(0.15 <= x <= 0.25 for x in m3)
assert len(set(m4)) == 40
def pct(v, p):
    v = sorted(v); h = (len(v) - 1) * p; lo = math.floor(h); hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])
ok = [r for r in rows if r["status"] == "ok"]
for k in ["position_rsme", "max_position_error_after_settle", "peak_force"]:
    v = [float(r[k]) for r in ok]
    mean = sum(v) / len(v); sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1))
    got = s["metrics"][k]
    for name, want in [("mean", mean), ("sd", sd), ("p5", pct(v, .05)), ("p50", pct(v, .5)), ("p95", pct(v, .95))]:
        assert abs(got[name] - want) <= 1e-12 * max(abs(want), 1e-300) + 1e-300, (k, name, got[name], want)
spec = 3e-4  # the paper's spec of pd_gravity (Section 5.4)
assert s["spec"] == spec
share = sum(1 for r in ok if float(r["max_position_error_after_settle"]) < spec) / 40
assert s["meeting_spec"] == share, (s["meeting_spec"], share)
assert s["stopped"] == sum(1 for r in rows if r["status"] not in ("ok", "invalid", "error")) / 40
PY
result "montecarlo summary = mean, sd, percentiles and the spec share recomputed from the CSV" $?
"$PY" - "$TMP/mc1.json" "$TMP/mc1.csv" <<'PY' 2>>"$TMP/err"
# Spearman's rank correlation of every metric with every drawn key, recomputed from the CSV
# (Pearson's correlation of the mid-ranks, over the runs that ended ok).
import csv, json, math, sys
s = json.load(open(sys.argv[1]))["summary"]; rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["status"] == "ok"]
def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i]); r = [0.0] * len(v); i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and v[order[j + 1]] == v[order[i]]: j += 1
        for k in range(i, j + 1): r[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return r
def spearman(x, y):
    a, b = ranks(x), ranks(y); ma, mb = sum(a) / len(a), sum(b) / len(b)
    sab = sum((p - ma) * (q - mb) for p, q in zip(a, b))
    saa = sum((p - ma) ** 2 for p in a); sbb = sum((q - mb) ** 2 for q in b)
    return None if saa == 0 or sbb == 0 else sab / math.sqrt(saa * sbb)
table = s["rank_correlation"]
assert sorted(table["position_rsme"]) == ["plant.m3", "plant.m4"], table["position_rsme"]
n = 0
for metric, row in table.items():
    assert metric in rows[0], metric
    for key, got in row.items():
        want = spearman([float(r[key]) for r in rows], [float(r[metric]) for r in rows])
        assert (got is None) == (want is None) and (got is None or abs(got - want) <= 1e-12), (metric, key, got, want)
        n += 1
assert n == 2 * len(table) and len(table) >= 6, n
assert table["position_rsme"]["plant.m4"] > 0.9
PY
result "montecarlo: the summary's rank correlations (every metric, every drawn key) = Spearman's from the CSV" $?
# A breakaway drawn relative to the drawn coulomb cannot fall below it (absolute draws of the two
# made invalid runs), and a correlated pair draws together.
REL="$TMP/mc_relative.toml"
printf '[controller]\ntype = "pd_gravity"\n[simulation]\nduration = %s\n[uncertainty]\n"plant.friction.coulomb" = {uniform = [1, 4]}\n"plant.friction.breakaway" = {relative_to = "plant.friction.coulomb", uniform = [1.1, 1.5]}\n"plant.m4" = {normal = [0.8, 0.2]}\ncorrelation = [["plant.m4", "plant.friction.coulomb", 0.8]]\n' "$MC_DURATION" >"$REL"
run montecarlo "$REL" --runs 40 --seed 3 --csv "$TMP/rel.csv" --json "$TMP/rel.json"
[ $RC -eq 0 ] && "$PY" - "$TMP/rel.csv" "$TMP/rel.json" <<'PY' 2>>"$TMP/err"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1]))); s = json.load(open(sys.argv[2]))["summary"]
assert len(rows) == 40 and all(r["status"] == "ok" for r in rows), [r["message"] for r in rows if r["status"] != "ok"]
c = [float(r["plant.friction.coulomb"]) for r in rows]; b = [float(r["plant.friction.breakaway"]) for r in rows]
m4 = [float(r["plant.m4"]) for r in rows]
assert all(1 <= x <= 4 for x in c) and all(1.1 - 1e-12 <= y / x <= 1.5 + 1e-12 for x, y in zip(c, b))
rank = lambda v: [sorted(v).index(x) for x in v]
a, d = rank(m4), rank(c); n = len(a)
rho = 1 - 6 * sum((x - y) ** 2 for x, y in zip(a, d)) / (n * (n * n - 1))
# the copula's (6 / pi) asin(0.4) = 0.79; independent draws give 0 +- 0.16
assert rho > 0.5, rho
assert s["invalid"] == 0
PY
result "montecarlo: breakaway relative_to coulomb stays in [1.1, 1.5] x coulomb; m4 and coulomb correlated" $?
printf '[uncertainty]\n"plant.friction.breakaway" = {relative_to = "plant.friction.coulomb", uniform = [1.1, 1.5]}\n' >"$TMP/bad_rel.toml"
run montecarlo "$TMP/bad_rel.toml" --runs 3
[ $RC -eq 2 ] && grep -q "bad_rel.toml:2:1" "$TMP/err" && grep -q 'relative_to = "plant.friction.coulomb" is not an entry of \[uncertainty\]' "$TMP/err"
result "[uncertainty] relative_to a key it does not draw: exit 2 naming the file, line and key" $?
"$PY" - "$TMP/mc1.csv" <<'PY' 2>>"$TMP/err"
# A payload the model does not know raises the tracking error of PD + gravity (its gravity
# compensation is the model's: the sag is about (m4 - 0.3) g / Kp): the error grows with the
# drawn m4 (rank correlation > 0.9).
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m4 = [float(r["plant.m4"]) for r in rows]; e = [float(r["position_rsme"]) for r in rows]
rank = lambda v: [sorted(v).index(x) for x in v]
a, b = rank(m4), rank(e); n = len(a)
rho = 1 - 6 * sum((x - y) ** 2 for x, y in zip(a, b)) / (n * (n * n - 1))
assert rho > 0.9, rho
PY
result "montecarlo: the error grows with the drawn payload (rank correlation > 0.9)" $?
run montecarlo "$MC" --runs 10 --set controller.type=computed_torque --json "$TMP/ct.json"
[ $RC -eq 0 ] && "$PY" -c "
import json; s=json.load(open('$TMP/ct.json'))['summary']; assert s['spec'] is None and s['meeting_spec'] is None" 2>>"$TMP/err" && grep -q "n/a" "$TMP/out"
result "montecarlo of computed torque without --spec: the spec share is n/a" $?
run montecarlo "$MC_MODEL" --runs 10 --set controller.type=computed_torque --spec 1e-6 --json "$TMP/ct2.json"
[ $RC -eq 0 ] && "$PY" -c "
import json; s=json.load(open('$TMP/ct2.json'))['summary']; assert s['spec'] == 1e-6 and s['meeting_spec'] == 1.0" 2>>"$TMP/err"
result "montecarlo --spec 1e-6: computed torque on its own (drawn) model meets it on every run" $?
printf '[uncertainty]\n"robot.mass" = {normal = [1.0, 0.2]}\n' >"$TMP/bad1.toml"
run montecarlo "$TMP/bad1.toml" --runs 3
[ $RC -eq 2 ] && grep -q "robot.mass" "$TMP/err" && grep -q "bad1.toml:2" "$TMP/err"
result "[uncertainty] with an unknown key: exit 2 naming it and its line" $?
printf '[uncertainty]\n"robot.m4" = {gauss = [1.0, 0.2]}\n' >"$TMP/bad2.toml"
run montecarlo "$TMP/bad2.toml" --runs 3
[ $RC -eq 2 ] && grep -q "unknown distribution 'gauss'" "$TMP/err"
result "[uncertainty] with an unknown distribution: exit 2 naming it" $?
printf '[uncertainty]\n"robot.m4" = {uniform = [1.0, 0.2]}\n' >"$TMP/bad3.toml"
run simulate "$TMP/bad3.toml"
[ $RC -eq 2 ] && grep -q "high must be >= low" "$TMP/err"
result "[uncertainty] uniform with high < low: exit 2 (every command reads the section)" $?
printf '[uncertainty]\n"robot.m4" = {normal = [0.3, 0.5]}\n' >"$TMP/neg.toml"
run montecarlo "$TMP/neg.toml" --runs 30 --csv "$TMP/neg.csv" --json "$TMP/neg.json"
[ $RC -eq 0 ] && "$PY" -c "
import csv, json; r=list(csv.DictReader(open('$TMP/neg.csv')))
bad=[x for x in r if float(x['robot.m4']) <= 0]; assert bad and all(x['status']=='invalid' and 'robot.m4' in x['message'] for x in bad)
assert all(x['status']=='ok' for x in r if float(x['robot.m4']) > 0)
s=json.load(open('$TMP/neg.json'))['summary']
assert s['invalid'] == len(bad) / 30 and s['invalid_by_key'] == {'robot.m4': len(bad) / 30}, s['invalid_by_key']" 2>>"$TMP/err" &&
  grep -q "invalid draws: [0-9.]*% (left out of the statistics; by key: robot.m4 [0-9.]*%)" "$TMP/out"
result "a draw that makes the scenario invalid (m4 <= 0) is that run's row, counted by key in the summary" $?
for i in 0 1; do "$BIN" montecarlo "$MC" --runs 40 --seed 3 --shard $i/2 --json "$TMP/mcs$i.json" >/dev/null 2>&1; done
"$BIN" merge "$TMP/mcs0.json" "$TMP/mcs1.json" -o "$TMP/mcm.json" >/dev/null 2>"$TMP/err"
cmp -s "$TMP/mcm.json" "$TMP/mc1.json"
result "montecarlo: two shards merged = one process, the summary included" $?
run montecarlo "$MC" --runs 12 --seed 3 --report "$TMP/mc.html"
[ $RC -eq 0 ] && grep -q '"study":' "$TMP/mc.html" && [ "$(grep -o '"label":"run [0-9]*' "$TMP/mc.html" | wc -l)" -eq 3 ]
result "montecarlo --report: the histograms' data and the worst 3 runs" $?
# A sweep over a scenario with [uncertainty]: each point with the same draws.
run sweep "$MC" --set controller.type=pd,pd_gravity --runs 5 --seed 3 --csv "$TMP/sw_mc.csv"
[ $RC -eq 0 ] && "$PY" - "$TMP/sw_mc.csv" "$TMP/mc1.csv" <<'PY' 2>>"$TMP/err"
import csv, sys
r = list(csv.DictReader(open(sys.argv[1]))); mc = list(csv.DictReader(open(sys.argv[2])))
assert len(r) == 10 and [x["run"] for x in r] == [str(i % 5) for i in range(10)]
assert [x["controller.type"] for x in r] == ["pd"] * 5 + ["pd_gravity"] * 5
for x in r:  # the same draws as montecarlo with the same seed, at every point
    assert x["plant.m4"] == mc[int(x["run"])]["plant.m4"]
for a, b in zip(r[5:], mc[:5]):  # pd_gravity points = montecarlo of the same runs
    assert a["position_rsme"] == b["position_rsme"]
PY
result "sweep x --runs: points x draws, run fastest, the draws of montecarlo at every point" $?

# MPI: test/cli/mpi_cli_test.sh (a test of its own, in a build with MPI).

cli_test_finish
