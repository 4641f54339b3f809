#!/usr/bin/env bash
# Edge inputs of the cpmsim command line, beyond cli_test.sh: odd scenario files (a directory,
# empty, binary, a path through a file), output paths that cannot be written (under a regular
# file, in /proc, a directory), a full disk (a file-size limit), huge and non-finite numbers,
# a run plan that overflows int64, a non-finite reference; outputs through symlinks (kept) and
# into FIFOs and /dev/null (written in place), '-' for standard output (that output alone, the
# summary on stderr; at most one); and bit-identical outputs across processes. Run by ctest as: bash robustness_cli_test.sh <cpmsim binary> <repo root>
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cli_test_setup robustness_cli_test "$@"
no_temporaries() { [ -z "$(find "$1" -maxdepth 1 -name '.*.tmp-*' -print -quit)" ]; }
same() { cmp -s "$1" "$2"; }           # byte for byte

# ---- odd scenario files: exit 2, the message names the file ---------------------------------
mkdir "$TMP/a_folder.toml"
run simulate "$TMP/a_folder.toml"
check "directory as the scenario: exit 2 (rc=$RC)" rc_is 2
check "directory as the scenario: says it is a directory" has "$ERR" "$TMP/a_folder.toml: is a directory"
run kinematics 0.6 0.425 0.3 --scenario "$TMP/a_folder.toml"
check "directory as kinematics --scenario: exit 2 (rc=$RC)" rc_is 2

printf '\000\001\002\377\376[robot]\000' >"$TMP/binary.toml"
run simulate "$TMP/binary.toml"
check "binary scenario: exit 2 (rc=$RC)" rc_is 2
check "binary scenario: file:line:col and invalid TOML" \
  bash -c 'grep -qE "binary\.toml:1:[0-9]+: invalid TOML" "$0"' "$ERR"

printf '[robot]\nL1 = 0.5\n' >"$TMP/plain.toml"
run simulate "$TMP/plain.toml/inner.toml"
check "scenario path through a regular file: exit 2 (rc=$RC)" rc_is 2
check "scenario path through a regular file: names it" has "$ERR" "$TMP/plain.toml/inner.toml: cannot open"
run simulate ""
check "empty scenario path: exit 2 (rc=$RC)" rc_is 2

# docs/scenario.md: every key defaults to the paper's value, and scenarios/paper_circle.toml spells out
# every default, so an empty file is the same run, to the byte.
: >"$TMP/empty.toml"
run simulate "$TMP/empty.toml" --csv "$TMP/empty.csv"
check "empty scenario: exit 0 (rc=$RC)" rc_is 0
run simulate "$SCN/paper_circle.toml" --csv "$TMP/paper_ref.csv"
check "empty scenario: the CSV of scenarios/paper_circle.toml, byte for byte" \
  same "$TMP/empty.csv" "$TMP/paper_ref.csv"

# ---- numbers: exit 2 -------------------------------------------------------------------------
# 10000 s at dt = 1e-15 s: 1e19 RK4 steps, beyond int64 (this once ran for ever).
printf '[simulation]\ndt = 1e-15\nsample_rate = 1\nduration = 10000\n' >"$TMP/overflow.toml"
run simulate "$TMP/overflow.toml"
check "1e19 RK4 steps: exit 2 at once (rc=$RC)" rc_is 2
check "1e19 RK4 steps: names file:line:col, the key and the limits" \
  has "$ERR" "overflow.toml:4:12: simulation.duration = 10000 s: 10001 samples and 1e+19 RK4 steps exceed the limits"
printf '[robot]\nL1 = 99999999999999999999\n' >"$TMP/int_overflow.toml"
run simulate "$TMP/int_overflow.toml"
check "integer beyond int64 in a scenario: exit 2, file:line (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "int_overflow.toml:2:" "$0"' "$ERR" "$RC"
printf '[robot]\nL1 = 1e400\n' >"$TMP/float_overflow.toml"
run simulate "$TMP/float_overflow.toml"
check "float beyond double in a scenario: exit 2, file:line (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && grep -qF "float_overflow.toml:2:" "$0"' "$ERR" "$RC"

for args in "1e400 0.425 0.3" "0.6 -1e400 0.3" "nan 0.425 0.3" "0.6 0.425 inf" \
            "99999999999999999999 0.425 0.3"; do
  # shellcheck disable=SC2086
  run kinematics $args
  check "kinematics $args: exit 2 (rc=$RC)" rc_is 2
done
run kinematics 0.6 0.425 0.3 --posture 99999999999999999999 -1 -1
check "kinematics --posture 99999999999999999999 -1 -1: exit 2 (rc=$RC)" rc_is 2
for args in "--dt 0" "--dt -1e-4" "--dt nan" "--dt inf" "--dt 1e-300" "--dt 1e400" \
            "--sample-rate 0" "--sample-rate -1000" "--sample-rate nan" "--sample-rate 1e400" \
            "--sample-rate 99999999999999999999"; do
  # shellcheck disable=SC2086
  run table3 $args --json "$TMP/t3_bad.json"
  check "table3 $args: exit 2, no JSON (rc=$RC)" bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' \
    "$TMP/t3_bad.json" "$RC"
done

# ---- a non-finite reference: rejected before the run (exit 2), nothing written ---------------
# omega = 1e200 rad/s: q_d stays finite but the reference acceleration r omega^2 = 1.75e399 m/s^2
# is inf, which the controllers would read.
printf '[trajectory]\nomega = 1e200\n' >"$TMP/inf_reference.toml"
run simulate "$TMP/inf_reference.toml" --json "$TMP/inf_reference.json" --csv "$TMP/inf_reference.csv"
check "non-finite reference: exit 2 (rc=$RC)" rc_is 2
check "non-finite reference: names q_d_ddot, t = 0 and 'not finite'" \
  bash -c 'grep -q "q_d_ddot(t = 0 s)" "$0" && grep -q "not finite" "$0" && grep -q "omega" "$0"' "$ERR"
check "non-finite reference: no output" \
  bash -c '[ ! -e "$0" ] && [ ! -e "$1" ]' "$TMP/inf_reference.json" "$TMP/inf_reference.csv"

# ---- an empty output name: exit 2 (not "no output") ------------------------------------------
for args in "table3 --json" "table3 --csv-dir" "table3 --report" "simulate $SCN/line.toml --csv" \
            "simulate $SCN/line.toml --json" "export-mjcf $SCN/line.toml -o"; do
  # shellcheck disable=SC2086
  run $args ""
  check "$args \"\": exit 2 (rc=$RC)" rc_is 2
  check "$args \"\": says the name is empty" has "$ERR" "an empty name"
done

# ---- output paths that cannot be written: exit 2, nothing left -------------------------------
run simulate "$SCN/line.toml" --json "$TMP/plain.toml/out.json"
check "--json under a regular file: exit 2 (rc=$RC)" rc_is 2
check "--json under a regular file: names the path" has "$ERR" "$TMP/plain.toml/out.json"
check "--json under a regular file: the file is untouched" \
  test "$(cat "$TMP/plain.toml")" = "$(printf '[robot]\nL1 = 0.5')"
run simulate "$SCN/line.toml" --csv "$TMP/a_folder.toml"
check "--csv is a directory: exit 2 (rc=$RC)" rc_is 2
check "--csv is a directory: says so" has "$ERR" "is a directory"
# /proc takes no new files, not even from root.
run simulate "$SCN/line.toml" --csv /proc/cpmsim_robustness_test.csv
check "--csv in /proc: exit 2 (rc=$RC)" rc_is 2
check "--csv in /proc: names the path" has "$ERR" "/proc/cpmsim_robustness_test.csv: cannot write"
check "--csv in /proc: nothing there" absent /proc/cpmsim_robustness_test.csv
cat /proc/version >"$TMP/version.before"
run kinematics 0.6 0.425 0.3 --json /proc/version
check "--json over /proc/version: exit 2 (rc=$RC)" rc_is 2
check "--json over /proc/version: unchanged" bash -c 'cat /proc/version | cmp -s - "$0"' "$TMP/version.before"
run table3 --csv-dir "$TMP/plain.toml" --json "$TMP/t3_file.json"
check "table3 --csv-dir is a regular file: exit 2, no JSON (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/t3_file.json" "$RC"

# ---- a full disk: a 64 KiB file-size limit (write fails with EFBIG, SIGXFSZ ignored) ----------
# The JSON (a few KiB) fits, the 4001-row CSV (about 2 MB) does not: neither may be left.
limited() { (trap '' XFSZ; ulimit -f 64; "$@"); }
mkdir "$TMP/full"
printf 'old\n' >"$TMP/full/kept.csv"
limited "$BIN" simulate "$SCN/paper_circle.toml" --json "$TMP/full/sim.json" \
  --csv "$TMP/full/kept.csv" >"$OUT" 2>"$ERR"
RC=$?
check "full disk, simulate: exit 2 (rc=$RC)" rc_is 2
check "full disk, simulate: names the CSV and says it cannot write" \
  has "$ERR" "$TMP/full/kept.csv: cannot write"
check "full disk, simulate: no JSON either (all or nothing)" absent "$TMP/full/sim.json"
check "full disk, simulate: the earlier file under the CSV's name is kept" \
  test "$(cat "$TMP/full/kept.csv")" = "old"
limited "$BIN" inverse-dynamics "$SCN/paper_circle.toml" --csv "$TMP/full/id.csv" >"$OUT" 2>"$ERR"
RC=$?
check "full disk, inverse-dynamics: exit 2, no CSV (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -e "$0" ]' "$TMP/full/id.csv" "$RC"
limited "$BIN" table3 --json "$TMP/full/t3.json" --csv-dir "$TMP/full/t3" >"$OUT" 2>"$ERR"
RC=$?
check "full disk, table3: exit 2 (rc=$RC)" rc_is 2
check "full disk, table3: no JSON, no CSV" \
  bash -c '[ ! -e "$0" ] && [ -z "$(find "$1" -type f -print -quit)" ]' "$TMP/full/t3.json" "$TMP/full/t3"
limited "$BIN" simulate "$SCN/paper_circle.toml" --json - --csv "$TMP/full/with_stdout.csv" \
  >"$OUT" 2>"$ERR"
RC=$?
check "full disk, simulate --json -: exit 2, nothing on stdout, no CSV (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -s "$0" ] && [ ! -e "$2" ]' "$OUT" "$RC" "$TMP/full/with_stdout.csv"
check "full disk: no temporary files left" \
  bash -c 'for d in "$@"; do [ -z "$(find "$d" -maxdepth 1 -name ".*.tmp-*" -print -quit)" ] || exit 1; done' \
  _ "$TMP/full" "$TMP/full/t3"

# ---- an output that is an input, or two outputs in one file: exit 2, nothing written ---------
mkdir "$TMP/same"
printf '[robot]\nm4 = 0.3\n' >"$TMP/same/self.toml"
cp "$TMP/same/self.toml" "$TMP/same/self.orig"
run simulate "$TMP/same/self.toml" --csv "$TMP/same/self.toml"
check "--csv over the scenario: exit 2 (rc=$RC)" rc_is 2
check "  the message names the option and the scenario" has "$ERR" "--csv $TMP/same/self.toml: the same file as the input scenario"
check "  the scenario is unchanged" same "$TMP/same/self.toml" "$TMP/same/self.orig"
ln -s self.toml "$TMP/same/link.toml"
run simulate "$TMP/same/self.toml" --report "$TMP/same/link.toml"
check "--report through a link to the scenario: exit 2 (rc=$RC)" rc_is 2
check "  the scenario is unchanged" same "$TMP/same/self.toml" "$TMP/same/self.orig"
run simulate "$TMP/same/self.toml" --json "$TMP/same/a.json" --csv "$TMP/same/./a.json"
check "--json and --csv naming one file: exit 2 (rc=$RC)" rc_is 2
check "  the message names both options" has "$ERR" "the same file for two outputs"
check "  nothing written" absent "$TMP/same/a.json"
run inverse-dynamics "$TMP/same/self.toml" --csv "$TMP/same/id.csv"
run merge "$TMP/same/id.csv" -o "$TMP/same/id.csv"
check "merge -o over one of its files: exit 2 (rc=$RC)" rc_is 2
run simulate "$TMP/same/self.toml" --json /dev/null --csv /dev/null
check "two outputs to /dev/null (a device, not a file): exit 0 (rc=$RC)" rc_is 0

# ---- what an output path names: a link stays a link, a FIFO or device stays what it is ----------
# The reference: the same command's output written to a plain new file.
run simulate "$SCN/line.toml" --json "$TMP/line.json" --csv "$TMP/line.csv"
check "plain outputs for the references: exit 0 (rc=$RC)" rc_is 0
mkdir "$TMP/links"
printf 'old\n' >"$TMP/links/target.json"
ln -s target.json "$TMP/links/link.json"
run simulate "$SCN/line.toml" --json "$TMP/links/link.json"
check "--json through a symlink: exit 0 (rc=$RC)" rc_is 0
check "--json through a symlink: the link is still a link to target.json" \
  bash -c '[ -L "$0" ] && [ "$(readlink "$0")" = target.json ]' "$TMP/links/link.json"
check "--json through a symlink: the target holds the JSON, byte for byte" \
  same "$TMP/links/target.json" "$TMP/line.json"
check "--json through a symlink: no temporary file left" no_temporaries "$TMP/links"
ln -s made.csv "$TMP/links/dangling.csv"
run simulate "$SCN/line.toml" --csv "$TMP/links/dangling.csv"
check "--csv on a dangling symlink: exit 0, the target is created (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && [ -L "$0" ] && [ -f "${0%/*}/made.csv" ]' "$TMP/links/dangling.csv" "$RC"
check "--csv on a dangling symlink: the new target holds the CSV" \
  same "$TMP/links/made.csv" "$TMP/line.csv"
ln -s no_folder/x.json "$TMP/links/nowhere.json"
run simulate "$SCN/line.toml" --json "$TMP/links/nowhere.json" --csv "$TMP/links/beside.csv"
check "--json on a link into a missing folder: exit 2 (rc=$RC)" rc_is 2
check "--json on a link into a missing folder: names the link and the folder" \
  bash -c 'grep -qF "$1 (a link to" "$0" && grep -qF "folder" "$0"' "$ERR" "$TMP/links/nowhere.json"
check "--json on a link into a missing folder: nothing written, the link kept" \
  bash -c '[ -L "$0" ] && [ ! -e "$1" ] && [ ! -e "${0%/*}/no_folder" ]' \
  "$TMP/links/nowhere.json" "$TMP/links/beside.csv"
mkfifo "$TMP/fifo"
cat "$TMP/fifo" >"$TMP/fifo.out" &
reader=$!
run simulate "$SCN/line.toml" --json "$TMP/fifo"
wait "$reader"
check "--json into a FIFO: exit 0 (rc=$RC)" rc_is 0
check "--json into a FIFO: still a FIFO" test -p "$TMP/fifo"
check "--json into a FIFO: the reader got the JSON, byte for byte" same "$TMP/fifo.out" "$TMP/line.json"
run simulate "$SCN/line.toml" --json /dev/null --csv /dev/null
check "--json and --csv /dev/null: exit 0 (rc=$RC)" rc_is 0
check "--json and --csv /dev/null: /dev/null is still a character device" test -c /dev/null

# ---- '-': standard output carries that output alone, the summary goes to stderr -------------
"$BIN" simulate "$SCN/line.toml" --json - 2>"$ERR" | "$PY" -m json.tool >"$OUT"
piped="${PIPESTATUS[0]} ${PIPESTATUS[1]}"
check "simulate --json - | python3 -m json.tool: both exit 0, stdout is JSON alone ($piped)" \
  test "$piped" = "0 0"
run simulate "$SCN/line.toml" --json -
check "simulate --json -: exit 0 (rc=$RC)" rc_is 0
check "simulate --json -: stdout is the JSON of --json FILE, byte for byte" same "$OUT" "$TMP/line.json"
check "simulate --json -: the summary is on stderr" has "$ERR" "position RSME"
run simulate "$SCN/line.toml" --csv - --json "$TMP/with_stdout.json"
check "simulate --csv - --json FILE: exit 0 (rc=$RC)" rc_is 0
check "simulate --csv -: stdout is the CSV, byte for byte" same "$OUT" "$TMP/line.csv"
check "simulate --csv - --json FILE: the file is written too" same "$TMP/with_stdout.json" "$TMP/line.json"
run kinematics 0.6 0.425 0.3 --json -
check "kinematics --json -: exit 0, JSON alone on stdout (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && /usr/bin/python3 -m json.tool "$0" >/dev/null' "$OUT" "$RC"
check "kinematics --json -: the table is on stderr" has "$ERR" "th_i1 rad"
run table3 --json -
check "table3 --json -: exit 0, JSON alone on stdout with 4 results (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && /usr/bin/python3 -c "import json,sys; assert len(json.load(open(sys.argv[1]))[\"results\"]) == 4" "$0"' \
  "$OUT" "$RC"
check "table3 --json -: the table is on stderr" has "$ERR" "Table 3, reproduced"
run inverse-dynamics "$SCN/line.toml" --csv -
check "inverse-dynamics --csv -: exit 0, the CSV header first on stdout (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && [ "$(head -n 1 "$0")" = "t,F_x,F_y,F_z,M_xx,M_yy,M_zz,K_x,K_y,K_z,F_fric_x,F_fric_y,F_fric_z" ]' "$OUT" "$RC"
check "inverse-dynamics --csv -: the peaks are on stderr" has "$ERR" "peak |F_x|"
run export-mjcf "$SCN/line.toml" -o "$TMP/line.xml"
run export-mjcf "$SCN/line.toml" -o -
check "export-mjcf -o -: exit 0, the MJCF of -o FILE on stdout (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && cmp -s "$0" "$2"' "$OUT" "$RC" "$TMP/line.xml"
run feasibility "$SCN/line.toml" --json -
check "feasibility --json -: exit 0, JSON alone on stdout (rc=$RC)" \
  bash -c '[ "$1" -eq 0 ] && /usr/bin/python3 -m json.tool "$0" >/dev/null' "$OUT" "$RC"
run simulate "$SCN/line.toml" --json - --csv -
check "two outputs on '-': exit 2 (rc=$RC)" rc_is 2
check "two outputs on '-': says standard output takes one" has "$ERR" "standard output can carry one output only"
check "two outputs on '-': nothing on stdout" test ! -s "$OUT"
run table3 --csv-dir -
check "table3 --csv-dir -: exit 2, no folder named '-' (rc=$RC)" bash -c '[ "$0" -eq 2 ] && [ ! -e ./- ]' "$RC"
run simulate "$TMP/bad_value_for_stdout.toml" --json - --csv "$TMP/bad_stdout.csv"
check "--json - on a missing scenario: exit 2, nothing on stdout, no CSV (rc=$RC)" \
  bash -c '[ "$1" -eq 2 ] && [ ! -s "$0" ] && [ ! -e "$2" ]' "$OUT" "$RC" "$TMP/bad_stdout.csv"

# ---- determinism: the same run gives the same bytes in another process -----------------------
for f in paper_circle zoh_500hz; do
  run simulate "$SCN/$f.toml" --json "$TMP/$f.1.json" --csv "$TMP/$f.1.csv"
  check "simulate $f, run 1: exit 0 (rc=$RC)" rc_is 0
  run simulate "$SCN/$f.toml" --json "$TMP/$f.2.json" --csv "$TMP/$f.2.csv"
  check "simulate $f, run 2: exit 0 (rc=$RC)" rc_is 0
  check "simulate $f: identical JSON" same "$TMP/$f.1.json" "$TMP/$f.2.json"
  check "simulate $f: identical CSV" same "$TMP/$f.1.csv" "$TMP/$f.2.csv"
done
# A third run from another folder with another environment (locale, no TMPDIR).
(cd / && env -i PATH=/usr/bin:/bin LC_ALL=C.UTF-8 "$BIN" simulate "$SCN/paper_circle.toml" \
   --json "$TMP/paper_circle.3.json" --csv "$TMP/paper_circle.3.csv" >/dev/null 2>&1)
check "simulate paper_circle from / with env -i: identical JSON" \
  same "$TMP/paper_circle.1.json" "$TMP/paper_circle.3.json"
check "simulate paper_circle from / with env -i: identical CSV" \
  same "$TMP/paper_circle.1.csv" "$TMP/paper_circle.3.csv"
run table3 --json "$TMP/t3.1.json" --csv-dir "$TMP/t3.1"
check "table3, run 1: exit 0 (rc=$RC)" rc_is 0
run table3 --json "$TMP/t3.2.json" --csv-dir "$TMP/t3.2"
check "table3, run 2: exit 0 (rc=$RC)" rc_is 0
check "table3: identical JSON" same "$TMP/t3.1.json" "$TMP/t3.2.json"
for c in pd pd_gravity pd_feedforward computed_torque; do
  check "table3: identical $c.csv" same "$TMP/t3.1/$c.csv" "$TMP/t3.2/$c.csv"
done
check "no temporary files left in the work folder" no_temporaries "$TMP"

cli_test_finish
