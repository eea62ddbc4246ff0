"""`pip install --no-build-isolation .` (pyproject.toml, setup.py) into a fresh venv that sees
Debian's numpy (--system-site-packages), with no package index (--no-index: nothing comes from
the network), then `import exmo` from another folder.

test_from_the_build_tree packages the module of ctest's build tree (EXMO_CMAKE_BUILD_DIR), so it
takes seconds; test_fresh_build is a user's `pip install .`: setup.py configures and builds the
module on its own in build-pip/cmake-<abi>/ of the source tree (ctest label `slow`: its first run
compiles the library, many minutes; later runs, and the user's installs, rebuild what changed).
"""

import json
import os
import pathlib
import subprocess
import sys
import sysconfig
import tempfile

import pytest

from conftest import SOURCE_DIR, project_version

BUILD_DIR = os.environ.get("EXMO_BUILD_DIR")
needs_ctest = pytest.mark.skipif(not BUILD_DIR, reason="run by ctest, which names the build tree")

CHECK = """
import json, exmo
machine = exmo.load_machine("exact")
plan = exmo.plan({"machine": "exact", "method": "ptp2", "space": "cylinders",
                  "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
                  "timing": {"mode": "time_optimal"}})
print(json.dumps({"file": exmo.__file__, "version": exmo.__version__,
                  "tip": machine.fk(joints=["30 deg", "-70 deg", "-60 deg"])["tip"].tolist(),
                  "samples": plan.summary["samples"], "repr": repr(machine)}))
"""


def install_and_import(tmp_path, cmake_tree=None):
    """Makes a venv, pip-installs the source tree into it (setup.py building in `cmake_tree`, or
    in its own build-pip/cmake-<abi>/) and runs CHECK in it from the temporary folder; returns
    CHECK's answer."""
    venv = tmp_path / "venv"
    # Debian's pip (and setuptools, wheel, numpy) are seen through the system site-packages.
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip",
                    str(venv)], check=True)
    python = str(venv / "bin" / "python")
    if subprocess.run([python, "-m", "pip", "--version"], capture_output=True).returncode != 0:
        pytest.skip(f"{sys.executable} has no pip (Debian: python3-pip)")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "EXMO_MACHINES_DIR", "EXMO_CMAKE_BUILD_DIR")}
    env.update(PIP_NO_INDEX="1")
    if cmake_tree:
        env.update(EXMO_CMAKE_BUILD_DIR=str(cmake_tree))
    result = subprocess.run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index",
                             "--no-cache-dir", str(SOURCE_DIR)],
                            cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    elsewhere = tempfile.gettempdir()
    answer = subprocess.run([python, "-c", CHECK], cwd=elsewhere, env=env, capture_output=True,
                            text=True)
    assert answer.returncode == 0, answer.stderr
    found = json.loads(answer.stdout)
    assert pathlib.Path(found["file"]).is_relative_to(venv), found["file"]
    assert found["version"] == project_version()
    assert found["samples"] > 1 and found["repr"].startswith("<exmo.Machine ")
    assert len(found["tip"]) == 2
    package = pathlib.Path(found["file"]).parent
    assert (package / "__init__.pyi").exists() and (package / "py.typed").exists()
    shown = subprocess.run([python, "-m", "pip", "show", "exmo"], env=env, capture_output=True,
                           text=True, check=True).stdout
    assert f"Version: {project_version()}" in shown and "Requires: numpy" in shown
    return found


@needs_ctest
def test_from_the_build_tree(tmp_path):
    install_and_import(tmp_path, pathlib.Path(BUILD_DIR))


@needs_ctest
def test_fresh_build(tmp_path):
    install_and_import(tmp_path)
    tree = SOURCE_DIR / "build-pip" / f"cmake-{sysconfig.get_config_var('SOABI')}"
    cache = (tree / "CMakeCache.txt").read_text()
    for option in ("EXMO_BUILD_TESTS:BOOL=OFF", "EXMO_BUILD_BENCH:BOOL=OFF",
                   "EXMO_BUILD_EXAMPLES:BOOL=OFF", "EXMO_BUILD_CLI:BOOL=OFF"):
        assert option in cache, option
