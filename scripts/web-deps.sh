#!/usr/bin/env bash
# Installs the npm packages pinned in web/package-lock.json (the libraries that HTML reports
# inline, and the headless-browser tools of their test) with `npm ci`, unless web/node_modules
# was already installed from the same package.json and package-lock.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
web="$root/web"
stamp="$web/node_modules/.cpmsim-lock-stamp"
want="$(cat "$web/package.json" "$web/package-lock.json" | sha256sum | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "web-deps: web/node_modules is up to date"
  exit 0
fi
for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "web-deps: $tool not found; run scripts/install-deps.sh (as root) first" >&2
    exit 1
  fi
done
echo "web-deps: npm ci in $web (node $(node --version), npm $(npm --version))"
(cd "$web" && npm ci --no-audit --no-fund --ignore-scripts)
echo "$want" >"$stamp"
