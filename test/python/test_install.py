"""cmake --install puts a package that imports and runs from the prefix alone."""
import os
import subprocess
import sys

import pytest


def test_installed_package_imports_from_the_prefix(tmp_path):
    build = os.environ.get("CPMSIM_BUILD_DIR")
    where = os.environ.get("CPMSIM_PYTHON_INSTALL_DIR")
    if not build or not where:
        pytest.skip("CPMSIM_BUILD_DIR / CPMSIM_PYTHON_INSTALL_DIR not set (ctest sets them)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True,
                   stdout=subprocess.DEVNULL)
    package = prefix / where / "cpmsim"
    assert (package / "__init__.py").is_file()
    code = ("import cpmsim, pathlib, sys; assert pathlib.Path(cpmsim.__file__).parent == pathlib.Path(sys.argv[1]); "
            "print(cpmsim.table3(threads=1)[3]['controller'])")
    env = {"PYTHONPATH": str(prefix / where), "PATH": os.environ.get("PATH", "")}
    out = subprocess.run([sys.executable, "-c", code, str(package)], check=True, env=env, cwd=tmp_path,
                         capture_output=True, text=True)
    assert out.stdout.strip() == "computed_torque"
