"""Each numbered script of examples/python runs and makes what it says."""

import os
import subprocess
import sys

import pytest

import exmo
from conftest import EXAMPLES

# The scripts import the same exmo as the tests, whatever the working directory.
PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(exmo.__file__)))

SCRIPTS = EXAMPLES / "python"


def run(script, *args, cwd):
    result = subprocess.run([sys.executable, str(SCRIPTS / script), *map(str, args)], cwd=cwd,
                            capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=PACKAGE_ROOT))
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_every_script_is_tested():
    tested = {"1_fk_ik.py", "2_ptp1_fig2.py", "3_simulate_fault.py", "4_batch_ptp2.py"}
    assert {p.name for p in SCRIPTS.glob("*.py")} == tested


def test_1_fk_ik(tmp_path):
    out = run("1_fk_ik.py", cwd=tmp_path)
    assert "configurations/s" in out and "unreachable: tip[" in out


def test_2_ptp1_fig2(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("2_ptp1_fig2.py", tmp_path, cwd=tmp_path)
    png = tmp_path / "ptp1-fig2.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "<exmo.Plan ptp1 on" in out


def test_3_simulate_fault(tmp_path):
    out = run("3_simulate_fault.py", tmp_path, cwd=tmp_path)
    assert "fault" in out and (tmp_path / "fault-sim" / "metrics.json").exists()


def test_4_batch_ptp2(tmp_path):
    out = run("4_batch_ptp2.py", 1000, cwd=tmp_path)
    assert "of 1000 programs planned" in out and "ms per program" in out
