#!/usr/bin/env bash
# The Python package installs with pip and builds as a wheel, offline, from this checkout
# (pyproject.toml and setup.py, which drive the project's CMake): in a fresh venv with Debian's
# site packages (numpy), `pip install --no-build-isolation --no-index` puts cpmsim there, its
# __version__ is `cpmsim --version`'s, it runs, it carries its type stubs, and mypy type-checks the
# examples against them. The build folder given is reused (CPMSIM_CMAKE_BUILD_DIR), so no second
# compile; `pip install` without it configures and builds in build/setuptools (docs/python.md).
# Usage: package_test.sh SOURCE_DIR BUILD_DIR CPMSIM
set -uo pipefail
SRC="$1"
BUILD="$2"
CLI="$3"
PY=/usr/bin/python3
fail=0
result() { if [ "$2" -eq 0 ]; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
unset PYTHONPATH

"$PY" -m venv --system-site-packages "$tmp/venv" >"$tmp/venv.log" 2>&1
result "python3 -m venv --system-site-packages" $?
(cd "$SRC" && CPMSIM_CMAKE_BUILD_DIR="$BUILD" "$tmp/venv/bin/pip" install --no-build-isolation \
   --no-index . >"$tmp/pip.log" 2>&1)
rc=$?
result "pip install --no-build-isolation --no-index (offline)" $rc
[ $rc -eq 0 ] || tail -20 "$tmp/pip.log"

want="$("$CLI" --version | awk '{print $2}')"
(cd "$tmp" && "$tmp/venv/bin/python" - "$want" "$tmp/venv" <<'PYEOF'
import pathlib, sys
import cpmsim
want, venv = sys.argv[1], pathlib.Path(sys.argv[2]).resolve()
assert cpmsim.__version__ == want, (cpmsim.__version__, want)
where = pathlib.Path(cpmsim.__file__).resolve()
assert venv in where.parents, f"imported from {where}, not from the venv"
package = where.parent
for name in ("py.typed", "_core.pyi"):
    assert (package / name).is_file(), f"{name} is not installed"
r = cpmsim.simulate(cpmsim.paper_scenario("pd"))
assert r.ok and r.metrics["position_rsme"] > 0.0, r
PYEOF
)
result "the installed cpmsim: __version__ = cpmsim --version ($want), imported from the venv, with py.typed and _core.pyi, runs" $?

(cd "$SRC" && CPMSIM_CMAKE_BUILD_DIR="$BUILD" "$PY" -m build --no-isolation --wheel --outdir "$tmp/dist" . \
   >"$tmp/build.log" 2>&1)
rc=$?
result "python3 -m build --no-isolation --wheel" $rc
[ $rc -eq 0 ] || tail -20 "$tmp/build.log"
"$PY" - "$tmp/dist" "$want" <<'PYEOF'
import pathlib, sys, zipfile
wheels = list(pathlib.Path(sys.argv[1]).glob(f"cpmsim-{sys.argv[2]}-*.whl"))
assert len(wheels) == 1, wheels
names = zipfile.ZipFile(wheels[0]).namelist()
for want in ("cpmsim/__init__.py", "cpmsim/py.typed", "cpmsim/_core.pyi"):
    assert want in names, (want, names)
assert any(n.startswith("cpmsim/_core.") and n.endswith(".so") for n in names), names
PYEOF
result "the wheel holds the package, the module, py.typed and the stubs" $?

(cd "$tmp" && mypy --no-incremental --python-executable "$tmp/venv/bin/python" --ignore-missing-imports \
   --check-untyped-defs "$SRC/examples/python" >"$tmp/mypy.log" 2>&1)
rc=$?
result "mypy --check-untyped-defs examples/python against the installed stubs" $rc
[ $rc -eq 0 ] || cat "$tmp/mypy.log"
exit $fail
