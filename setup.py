"""Builds the extension cpmsim._core with the project's CMake (pyproject.toml has the metadata).

`pip install --no-build-isolation .` and `python3 -m build --no-isolation --wheel` run it: it
configures the project in setuptools' build folder for the Python that runs it (its headers and
numpy), builds the target cpmsim_python (the library and the bindings, not the tool, tests or
benchmarks) and puts the module and its type stubs (_core.pyi, when mypy's stubgen is there) into
the package. CPMSIM_CMAKE_BUILD_DIR=DIR takes an existing configured build folder instead (its
cache decides the options), which is what the test python_package does with the tests' build.
CPMSIM_CMAKE_ARGS adds options to the configure (e.g. "-DCPMSIM_WITH_MUJOCO=OFF").
"""
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    """The project's version, as project() in CMakeLists.txt declares it (cpmsim --version)."""
    m = re.search(r"^project\(cpmsim VERSION (\S+)", (ROOT / "CMakeLists.txt").read_text(), re.M)
    if not m:
        sys.exit("setup.py: no 'project(cpmsim VERSION ...' in CMakeLists.txt")
    return m.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        given = os.environ.get("CPMSIM_CMAKE_BUILD_DIR")
        build = pathlib.Path(given).resolve() if given else pathlib.Path(self.build_temp).resolve() / "cmake"
        if not given:
            build.mkdir(parents=True, exist_ok=True)
            configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                         f"-DPython3_EXECUTABLE={sys.executable}", "-DCPMSIM_WITH_PYTHON=ON",
                         "-DCPMSIM_BUILD_CLI=OFF", "-DCPMSIM_BUILD_TESTS=OFF",
                         "-DCPMSIM_BUILD_EXAMPLES=OFF", "-DCPMSIM_BUILD_BENCHMARKS=OFF",
                         *shlex.split(os.environ.get("CPMSIM_CMAKE_ARGS", ""))]
            subprocess.run(configure, check=True)
        elif not (build / "CMakeCache.txt").is_file():
            sys.exit(f"setup.py: CPMSIM_CMAKE_BUILD_DIR={given} is not a configured CMake build folder")
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "cpmsim_python", "-j", jobs],
                       check=True)
        package = build / "python" / "cpmsim"
        modules = sorted(package.glob("_core*.so"))
        if len(modules) != 1:
            sys.exit(f"setup.py: expected one _core*.so in {package}, found {len(modules)}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(modules[0], target)
        stubs = package / "_core.pyi"
        if stubs.is_file():
            shutil.copy2(stubs, target.parent / "_core.pyi")


# setuptools works in build/setuptools (beside the CMake build folder build/, in .gitignore).
setup(version=version(), ext_modules=[Extension("cpmsim._core", sources=[])],
      options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build/setuptools"}},
      cmdclass={"build_ext": CMakeBuild})
