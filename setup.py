"""Builds the Python package exmo with the project's CMake, for `pip install --no-build-isolation .`
(docs/python.md, "Install with pip").

The version is CMakeLists.txt's project(exmo VERSION ...). The compiled module is built by CMake
with only what it needs (no CLI, desk, tests, benchmarks or examples) for the interpreter that runs
pip, in a build tree of its own under build-pip/, which later installs reuse. EXMO_CMAKE_BUILD_DIR
names another tree: one already configured (`cmake -S . -B build`) is built as it is, with its own
options and interpreter; a new one is configured as build-pip/'s.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = pathlib.Path(__file__).resolve().parent
# report.html, which Plan.write writes, embeds the uPlot plotting library from npm.
UPLOT = SOURCE / "web" / "node_modules" / "uplot" / "dist" / "uPlot.iife.min.js"


def project_version():
    text = (SOURCE / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*exmo\s+VERSION\s+([0-9][0-9.]*)", text)
    if not match:
        raise SystemExit("setup.py: CMakeLists.txt has no project(exmo VERSION ...)")
    return match.group(1)


class CMakeBuild(build_ext):
    """Builds exmo._exmo with CMake and copies it where setuptools packages it."""

    def build_extension(self, ext):
        cmake = shutil.which("cmake")
        if not cmake:
            raise SystemExit("setup.py: cmake is not on PATH (`make deps` installs it)")
        given = os.environ.get("EXMO_CMAKE_BUILD_DIR")
        tree = pathlib.Path(given or BUILD_BASE / f"cmake-{sysconfig.get_config_var('SOABI')}")
        tree = tree.resolve()
        # A tree given configured (`cmake -S . -B build`) is built as it is configured; any other
        # is (re)configured, which keeps what an earlier install built there.
        if not (given and (tree / "CMakeCache.txt").exists()):
            if not UPLOT.exists():
                raise SystemExit(
                    "setup.py: web/node_modules is missing: report.html embeds the uPlot plotting "
                    "library from npm. Run `make deps` (or `cd web && npm ci`) once, then pip "
                    "install again.")
            configure = [cmake, "-S", str(SOURCE), "-B", str(tree), "-DCMAKE_BUILD_TYPE=Release",
                         "-DEXMO_BUILD_TESTS=OFF", "-DEXMO_BUILD_BENCH=OFF",
                         "-DEXMO_BUILD_EXAMPLES=OFF", "-DEXMO_BUILD_CLI=OFF",
                         "-DEXMO_BUILD_PYTHON=ON",
                         # a venv's interpreter as the one it was made from, so that one tree
                         # serves every venv of it
                         f"-DPython3_EXECUTABLE={os.path.realpath(sys.executable)}"]
            if shutil.which("ninja") and not (tree / "CMakeCache.txt").exists():
                configure += ["-G", "Ninja"]
            subprocess.run(configure, check=True)
        subprocess.run([cmake, "--build", str(tree), "--target", "_exmo"], check=True)
        name = "_exmo" + sysconfig.get_config_var("EXT_SUFFIX")
        built = tree / "python" / "exmo" / name
        if not built.exists():
            raise SystemExit(f"setup.py: {built} was not built: is {tree} configured for this "
                             f"interpreter, {sys.executable}?")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


try:
    import wheel  # noqa: F401  (setuptools before 70.1 builds wheels with it)
except ImportError:
    raise SystemExit(f"setup.py: {sys.executable} has no `wheel` package, which pip needs to "
                     "build exmo without build isolation: use Debian's /usr/bin/python3 "
                     "(python3-wheel) or a venv of it, `python3 -m venv --system-site-packages`")

# setuptools' own files go beside CMake's, not into build/, the project's usual build tree.
BUILD_BASE = SOURCE / "build-pip"
BUILD_BASE.mkdir(exist_ok=True)

setup(
    version=project_version(),
    packages=["exmo"],
    package_dir={"": "python"},
    package_data={"exmo": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("exmo._exmo", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(BUILD_BASE)}, "egg_info": {"egg_base": str(BUILD_BASE)}},
    zip_safe=False,
)
