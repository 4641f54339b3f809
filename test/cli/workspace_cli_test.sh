#!/usr/bin/env bash
# End-to-end checks of workspace --report: a bad assets folder fails before the computation and
# writes nothing, a report that cannot be written leaves no --json or --csv behind, and the data
# embedded in a report decode (with a decoder written here from the format of report.hpp) to the
# rows of the --csv of the same run. The page itself is checked in chromium by
# workspace_report_browser_test.mjs. Run by ctest as:
#   bash workspace_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup workspace_cli_test "$@"

CIRCLE="$SCN/paper_circle.toml"
# A coarse grid: about 1700 usable points, a fraction of a second.
GRID=(--resolution 0.1)

# ---- a bad assets folder: exit 2 before the computation, nothing written ----------------------
NONE="$TMP/no_assets"
run workspace "$CIRCLE" "${GRID[@]}" --json "$TMP/a.json" --csv "$TMP/a.csv" --report "$TMP/a.html" \
  --report-assets "$NONE"
check "--report-assets without the libraries: exit 2 (rc=$RC)" rc_is 2
check "--report-assets without the libraries: names the missing file" \
  has "$ERR" "$NONE/three/build/three.min.js"
# The summary is printed after the computation: none means it did not run.
check "--report-assets without the libraries: fails before the computation (no summary)" test ! -s "$OUT"
check "--report-assets without the libraries: no report, JSON or CSV" \
  bash -c '[ ! -e "$0" ] && [ ! -e "$1" ] && [ ! -e "$2" ]' "$TMP/a.html" "$TMP/a.json" "$TMP/a.csv"
CPMSIM_REPORT_ASSETS="$NONE" timeout 300 "$BIN" workspace "$CIRCLE" "${GRID[@]}" --csv "$TMP/b.csv" \
  --report "$TMP/b.html" >"$OUT" 2>"$ERR"
RC=$?
check "CPMSIM_REPORT_ASSETS without the libraries: exit 2, nothing written (rc=$RC)" \
  bash -c '[ "$0" -eq 2 ] && [ ! -s "$1" ] && [ ! -e "$2" ] && [ ! -e "$3" ]' "$RC" "$OUT" "$TMP/b.html" "$TMP/b.csv"

# ---- a report that cannot be written: neither --json nor --csv is left ------------------------
# /proc takes no new files, not even from root; the path passes the check before the computation
# (its folder exists), so the write itself fails, after the JSON's and the CSV's temporary files.
run workspace "$CIRCLE" "${GRID[@]}" --json "$TMP/c.json" --csv "$TMP/c.csv" \
  --report /proc/cpmsim_workspace_cli_test.html
check "--report in /proc: exit 2 (rc=$RC)" rc_is 2
check "--report in /proc: names the path" has "$ERR" "/proc/cpmsim_workspace_cli_test.html: cannot write"
check "--report in /proc: the computation ran (its summary)" has "$OUT" "usable grid points"
check "--report in /proc: no JSON and no CSV left" \
  bash -c '[ ! -e "$0" ] && [ ! -e "$1" ] && [ -z "$(ls -A "$2" | grep -F tmp-)" ]' "$TMP/c.json" "$TMP/c.csv" "$TMP"
run workspace "$CIRCLE" "${GRID[@]}" --csv "$TMP/d.html" --report "$TMP/d.html"
check "--report and --csv the same file: exit 2 (rc=$RC)" rc_is 2
check "--report and --csv the same file: nothing written" absent "$TMP/d.html"
run workspace "$CIRCLE" "${GRID[@]}" --report "$TMP/no_such_dir/e.html"
check "--report in a missing folder: exit 2 before the computation (rc=$RC)" \
  bash -c '[ "$0" -eq 2 ] && [ ! -s "$1" ]' "$RC" "$OUT"
check "--report in a missing folder: names it" has "$ERR" "no_such_dir"

# ---- a report: its data are the CSV's rows ----------------------------------------------------
run workspace "$CIRCLE" "${GRID[@]}" --json "$TMP/w.json" --csv "$TMP/w.csv" --report "$TMP/w.html"
check "workspace --report: exit 0 (the circle lies inside) (rc=$RC)" rc_is 0
check "workspace --report: writes an HTML page" bash -c 'head -c 15 "$0" | grep -qF "<!DOCTYPE html>"' "$TMP/w.html"
run workspace "$CIRCLE" "${GRID[@]}" --csv "$TMP/w_alone.csv"
check "--report leaves the CSV as it is without it" cmp -s "$TMP/w.csv" "$TMP/w_alone.csv"
"$PY" - "$TMP/w.html" "$TMP/w.csv" "$TMP/w.json" >"$TMP/decode.out" 2>&1 <<'EOF'
# The columns decoded from the layout documented at report_data (include/cpmsim/output/report.hpp)
# and the points rebuilt from workspace_report_data's runs, against the CSV of the same run.
import base64, json, re, sys
import numpy as np

html, csv_file, json_file = sys.argv[1:4]
text = open(html, encoding="utf-8").read()
m = re.search(r'<script type="application/json" id="cpmsim-data">(.*?)</script>', text, re.S)
d = json.loads(m.group(1))
figures = json.load(open(json_file))

def column(c):
    assert c["type"] == "float32-delta2", c["type"]
    raw = base64.b64decode(c["base64"])
    keys, pos, k1, k2 = [], 0, 0, 0
    for _ in range(c["n"]):
        z, shift = 0, 0
        while True:
            b = raw[pos]; pos += 1
            z |= (b & 0x7F) << shift; shift += 7
            if not b & 0x80: break
        d2 = (z >> 1) ^ -(z & 1)
        key = (d2 + 2 * k1 - k2) & 0xFFFFFFFF
        keys.append(key); k2, k1 = k1, key
    assert pos == len(raw), "bytes left over"
    keys = np.array(keys, dtype=np.uint64)
    bits = np.where(keys & 0x80000000, (~keys & 0x7FFFFFFF) | 0x80000000, keys).astype(np.uint32)
    return bits.view(np.float32).astype(np.float64)

failures = []
def expect(name, ok):
    print(("ok   " if ok else "FAIL ") + name)
    if not ok: failures.append(name)

rows = np.genfromtxt(csv_file, delimiter=",", names=True)
n = d["points"]["n"]
expect(f"schema cpmsim-workspace-report/1 ({d['schema']})", d["schema"] == "cpmsim-workspace-report/1")
expect(f"{n} points: the CSV's rows and the JSON's usable points",
       n == len(rows) == figures["usable_points"] and n > 100)
w = d["workspace"]
h, lo = w["resolution"], w["box"]["min"]
runs = {k: column(v) for k, v in d["points"]["runs"].items()}
expect("the runs hold every point", int(runs["n"].sum()) == n)
xyz, grid = [[], [], []], [[], [], []]
for i, j, k, length in zip(runs["i"], runs["j"], runs["k"], runs["n"]):
    for t in range(int(length)):
        # compute_workspace's arithmetic: lo = box_min + h index, centre = lo + h / 2
        for a, index in enumerate((i + t, j, k)):
            xyz[a].append((lo[a] + h * index) + 0.5 * h)
            grid[a].append(index)
for a, name in enumerate("xyz"):
    expect(f"{name} rebuilt from the runs: the CSV's, exactly", np.array_equal(np.array(xyz[a]), rows[name]))
orders = set()
for name in ["min_measure", "min_limb", "mass_condition", "K_x", "K_y", "K_z", "force_capability"]:
    want = rows[name].astype(np.float32).astype(np.float64)
    stored = column(d["points"][name])
    # Stored with axis a fastest, then a + 1, then a + 2: back to grid order.
    a = "xyz".index(d["points"]["order"][name])
    orders.add(a)
    perm = np.lexsort((grid[a], grid[(a + 1) % 3], grid[(a + 2) % 3]))
    got = np.empty(n)
    got[perm] = stored
    expect(f"{name} (stored along {'xyz'[a]}): the CSV's, rounded to float32",
           np.array_equal(np.where(np.isfinite(want), want, np.nan), got, equal_nan=True))
# K_x varies least along y, K_y along x (the limbs' planes): both orders are exercised.
expect(f"the columns use more than one order ({sorted(orders)})", len(orders) > 1)
expect("the path: 400 samples", d["path"] is not None and d["path"]["samples"]["x"]["n"] == 400)
expect("the path: inside as the JSON says", d["path"]["inside"] == figures["path"]["inside"])
expect("the volume and its bound are the JSON's",
       w["volume"] == figures["volume"] and w["volume_error_bound"] == figures["volume_error_bound"])
sys.exit(1 if failures else 0)
EOF
result "the embedded data decode to the CSV's rows" $?
sed 's/^/       /' "$TMP/decode.out"

cli_test_finish
