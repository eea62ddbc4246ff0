"""exmo.simulate against `exmo simulate` on the same programs, with faults and options."""

import json

import numpy as np
import pytest

import exmo
from conftest import EXAMPLES, assert_columns_match, counted_while, read_csv, run_cli

# tracking.csv's decimals (docs/formats.md, "CSV files"): every other column 9.
TRACKING_DECIMALS = {"t": 6, "boom_u": 6, "arm_u": 6, "bucket_u": 6, "flow_shared": 0,
                     "plan_t": 6, "rate": 6}

STUCK = {"kind": "valve_stuck", "drive": "bucket", "at": "3 s"}


def cli_simulation(tmp_path, program, *args):
    out = tmp_path / "cli"
    # A run that ends in a stop exits 3, and still writes its files.
    result = run_cli("simulate", program, "--out", out, *args, check=False)
    assert result.returncode in (0, 3), result.stderr
    header, columns = read_csv(out / "tracking.csv")
    with open(out / "metrics.json") as file:
        return header, columns, json.load(file)


def assert_json_close(ours, theirs, where=""):
    if isinstance(theirs, dict):
        assert ours.keys() == theirs.keys(), where
        for key in theirs:
            assert_json_close(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(theirs, list):
        assert len(ours) == len(theirs), where
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_json_close(a, b, f"{where}[{i}]")
    elif isinstance(theirs, float):
        assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-15), where
    else:
        assert ours == theirs, where


@pytest.mark.parametrize("program", ["ptp1-fig1.yaml", "ptp2-fig3.yaml", "cycle-trench.yaml"])
def test_simulation_matches_the_cli(program, tmp_path):
    header, columns, metrics = cli_simulation(tmp_path, EXAMPLES / program)
    run = exmo.simulate(EXAMPLES / program)
    assert_columns_match(run.tracking, columns, header, TRACKING_DECIMALS)
    assert run.tracking["flow_shared"].dtype == bool
    assert_json_close(run.metrics, metrics)
    assert run.events == run.metrics["events"]


def test_a_fault_and_options_as_on_the_command_line(tmp_path):
    program = EXAMPLES / "ptp1-fig1.yaml"
    header, columns, metrics = cli_simulation(
        tmp_path, program, "--fault", json.dumps(STUCK), "--controller", "feedforward")
    run = exmo.simulate(program, faults=[STUCK], feedforward=True)
    assert_columns_match(run.tracking, columns, header, TRACKING_DECIMALS)
    assert_json_close(run.metrics, metrics)
    kinds = [event["kind"] for event in run.events]
    assert "fault" in kinds and "stop" in kinds
    # a fault given as YAML text, as `--fault` takes it
    again = exmo.simulate(program, faults=["{kind: valve_stuck, drive: bucket, at: 3 s}"],
                          feedforward=True)
    assert again.metrics == run.metrics


def test_options_over_the_programs_simulation_section():
    program = {"machine": "exact", "method": "ptp2", "space": "cylinders",
               "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
               "timing": {"mode": "pump"}, "simulation": {"settle_time": "1 s"}}
    short = exmo.simulate(program)
    longer = exmo.simulate(program, settle_time="3 s", seed=7)
    assert longer.tracking["t"][-1] > short.tracking["t"][-1] + 1.5


def test_simulation_write_writes_what_the_cli_writes(tmp_path):
    program = EXAMPLES / "ptp2-fig3.yaml"
    run_cli("simulate", program, "--out", tmp_path / "cli", "--fault", json.dumps(STUCK))
    exmo.simulate(program, faults=[STUCK]).write(tmp_path / "py")
    for name in ("tracking.csv", "metrics.json", "setpoints.csv", "summary.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "report.html").exists()


def test_the_gil_is_released_during_simulate():
    run, during = counted_while(lambda: exmo.simulate(EXAMPLES / "cycle-trench.yaml"))
    assert run.tracking["t"].size > 0 and during > 0
    np.testing.assert_array_equal(run.plan.table["t"][:3], [0.0, 0.01, 0.02])
