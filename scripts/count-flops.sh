#!/usr/bin/env bash
# Counts the floating-point operations of a function of a linked binary and of every cpmsim::
# function it calls, in the disassembly (objdump, binutils): multiplications, additions
# (subtractions included), divisions and square roots, a packed instruction counting as two, an
# FMA as one of each; sign changes (xorpd/andpd) apart. Also counts backward jumps before each
# function's first return: GCC lays out the path it expects first and the failure blocks after
# it (jumps among those are counted apart, backward_jumps_after_return). With none on the main
# path, each of its instructions runs at most once per call, and the static count is the dynamic
# one of a call that succeeds. GCC's "[clone .cold]" parts (failures) are left out.
# "instructions": every instruction of the main paths (up to each function's first return).
# Usage: scripts/count-flops.sh BINARY [FUNCTION]   (default cpmsim::compute_dynamics)
# Prints lines "key value" (the --ops input of bench/benchmarks_md).
set -euo pipefail
bin="${1:?usage: count-flops.sh BINARY [FUNCTION]}"
root_fn="${2:-cpmsim::compute_dynamics}"
if [[ ! -f "$bin" ]]; then
  echo "count-flops.sh: $bin: no such file" >&2
  exit 2
fi
objdump -d -C --no-show-raw-insn "$bin" | awk -v root="$root_fn" '
  function hex(s,   i, v) {  # mawk has no strtonum
    v = 0; s = tolower(s)
    for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
    return v
  }
  /^[0-9a-f]+ <.*>:$/ {
    cur = $0; sub(/^[0-9a-f]+ </, "", cur); sub(/>:$/, "", cur)
    start[cur] = hex($1); n[cur] = 0; next
  }
  /^$/ { cur = ""; next }
  cur != "" && /^ *[0-9a-f]+:\t/ {
    line = $0; addr = line; sub(/:.*/, "", addr); gsub(/ /, "", addr)
    ins = line; sub(/^[^\t]*\t/, "", ins)
    n[cur]++; A[cur, n[cur]] = hex(addr); I[cur, n[cur]] = ins
  }
  END {
    # The root: the first function whose name starts with root followed by "(".
    # (Not a "[clone .cold]" part: GCC moves paths it expects not to run there.)
    for (f in start) if (index(f, root "(") == 1 && f !~ /\[clone/) { stack[++sp] = f; queued[f] = 1; found = 1; break }
    if (!found) { print "count-flops.sh: no function " root " in the binary" > "/dev/stderr"; exit 2 }
    mul = add = dv = sq = neg = back = back_late = total = 0; names = ""
    while (sp > 0) {
      f = stack[sp--]; seen_ret = 0
      short = f; sub(/\(.*/, "", short); names = names (names == "" ? "" : ",") short
      for (k = 1; k <= n[f]; k++) {
        ins = I[f, k]; split(ins, w, /[ \t]+/); m = w[1]
        if (!seen_ret && m !~ /^nop/) total++
        if (m ~ /^v?mul(sd|pd)$/)      mul += (m ~ /pd$/) ? 2 : 1
        else if (m ~ /^v?(add|sub)(sd|pd)$/) add += (m ~ /pd$/) ? 2 : 1
        else if (m ~ /^v?div(sd|pd)$/) dv += (m ~ /pd$/) ? 2 : 1
        else if (m ~ /^v?sqrt(sd|pd)$/) sq += (m ~ /pd$/) ? 2 : 1
        else if (m ~ /^vf(n)?m(add|sub)[0-9]+(sd|pd)$/) { c = (m ~ /pd$/) ? 2 : 1; mul += c; add += c }
        else if (m ~ /^v?(xor|and)(pd|ps)$/) neg++
        else if (m == "ret") seen_ret = 1
        else if (m ~ /^j/ && w[2] ~ /^[0-9a-f]+$/ && hex(w[2]) < A[f, k] && hex(w[2]) >= start[f]) {
          if (seen_ret) back_late++; else back++
        }
        else if (m == "call" && match(ins, /<cpmsim::.*>$/)) {
          callee = substr(ins, RSTART + 1, RLENGTH - 2)
          if (callee !~ /\+0x/ && !(callee in queued) && (callee in start)) {
            stack[++sp] = callee; queued[callee] = 1
          }
        }
      }
    }
    printf "mul %d\nadd %d\ndiv %d\nsqrt %d\nneg %d\ninstructions %d\nbackward_jumps %d\nbackward_jumps_after_return %d\nfunctions %s\n", mul, add, dv, sq, neg, total, back, back_late, names
  }'
