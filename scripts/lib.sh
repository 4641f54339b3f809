# Sourced by the scripts that compute the tables and figures of the README and docs/:
#   source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
#   table_script_setup NAME "${1:-}" "${2:-}"     # [CPMSIM] [OUT_DIR]
# sets root (the repository), cli (CPMSIM, default build/cpmsim), tmp (OUT_DIR, created and kept,
# or a temporary folder removed at exit) and py (Debian's Python 3: the figures are computed with
# the interpreter the project is tested against, not whichever python3 comes first on the PATH).
table_script_setup() {  # table_script_setup NAME [CPMSIM] [OUT_DIR]
  local name=$1
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  cli="${2:-$root/build/cpmsim}"
  if [ ! -x "$cli" ]; then
    echo "$name: $cli is not an executable (build it first: bash scripts/build.sh)" >&2
    exit 2
  fi
  py=/usr/bin/python3
  if [ ! -x "$py" ]; then
    echo "$name: needs Debian's Python 3 at $py (apt-get install python3)" >&2
    exit 2
  fi
  if [ -n "${3:-}" ]; then
    tmp="$3"
    mkdir -p "$tmp"
  else
    tmp="$(mktemp -d)"
    trap 'rm -rf "$tmp"' EXIT
  fi
}
