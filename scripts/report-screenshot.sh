#!/usr/bin/env bash
# Makes the README's screenshot docs/report.png from the main job's report (out/report.html,
# written by scripts/run-paper.sh): headless chromium at 1440 px, the top of the page.
# Usage: report-screenshot.sh [REPORT.html [OUT.png]]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
report="${1:-$root/out/report.html}"
out="${2:-$root/docs/report.png}"
if [ ! -f "$report" ]; then
  echo "report-screenshot: $report not found; run scripts/run-paper.sh first" >&2
  exit 2
fi
CPMSIM_WITH_BROWSER=1 bash "$root/scripts/install-deps.sh"
bash "$root/scripts/web-deps.sh"
mkdir -p "$(dirname "$out")"
node "$root/web/screenshot.mjs" "$report" "$out"
