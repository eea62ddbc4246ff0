"""`cmake --install` puts the package into Python's platform site-packages under the prefix,
and the installed package imports and plans on its own (away from the build tree)."""

import os
import pathlib
import subprocess
import sys
import sysconfig

import pytest

BUILD_DIR = os.environ.get("EXMO_BUILD_DIR")
CMAKE = os.environ.get("CMAKE_COMMAND", "cmake")


@pytest.mark.skipif(not BUILD_DIR, reason="run by ctest, which names the build tree")
def test_installed_package_imports(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([CMAKE, "--install", BUILD_DIR, "--prefix", str(prefix)], check=True,
                   capture_output=True)
    # platlib relative to its scheme's base, as the install lays it out under the prefix
    relative = os.path.relpath(sysconfig.get_path("platlib"), sysconfig.get_config_var("base"))
    candidates = [prefix / relative] + list(prefix.glob("lib/python3*/*-packages"))
    site = next(p for p in candidates if (p / "exmo" / "__init__.py").exists())
    assert (site / "exmo" / "__init__.pyi").exists() and (site / "exmo" / "py.typed").exists()
    script = ("import exmo; p = exmo.plan({'machine': 'exact', 'method': 'ptp2', "
              "'space': 'cylinders', 'points': [[1.089781, 1.194685, 1.052883], "
              "[1.089811, 1.371385, 1.084743]], 'timing': {'mode': 'time_optimal'}}); "
              "print(exmo.__file__, p.summary['samples'])")
    env = dict(os.environ, PYTHONPATH=str(site))
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env,
                            capture_output=True, text=True, check=True)
    installed, samples = result.stdout.split()
    assert pathlib.Path(installed).is_relative_to(site) and int(samples) > 1
