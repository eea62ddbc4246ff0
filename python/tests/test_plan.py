"""exmo.plan against `exmo plan` on the same programs, column by column, and round trips
through Plan.write."""

import json

import numpy as np
import pytest

import exmo
from conftest import EXAMPLES, assert_columns_match, read_csv, run_cli

PROGRAMS = ["ptp1-fig1.yaml", "ptp2-fig3.yaml", "ptp2-fig4.yaml", "cpc-fig7.yaml",
            "cycle-trench.yaml", "cycle-slope.yaml", "teach-in-cycle.yaml",
            "urdf/ptp2-joints.yaml", "urdf/cpc-line.yaml"]
SETPOINT_DECIMALS = {"t": 3}  # every other column 9 (docs/formats.md, "CSV files")

FIG3 = {
    "machine": "exact",
    "sample_time": "10 ms",
    "method": "ptp2",
    "space": "cylinders",
    "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
    "interpolation": "linear",
    "timing": {"mode": "time_optimal"},
}


def assert_summary_equal(ours, theirs):
    assert ours.keys() == theirs.keys()
    for key, value in theirs.items():
        if isinstance(value, float):
            assert ours[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
        elif isinstance(value, dict):
            assert_summary_equal(ours[key], value)
        else:
            assert ours[key] == value, key


@pytest.mark.parametrize("program", PROGRAMS)
def test_plan_matches_the_cli_column_by_column(program, tmp_path):
    run_cli("plan", EXAMPLES / program, "--out", tmp_path)
    header, columns = read_csv(tmp_path / "setpoints.csv")
    planned = exmo.plan(EXAMPLES / program)
    assert_columns_match(planned.table, columns, header, SETPOINT_DECIMALS)
    with open(tmp_path / "summary.json") as file:
        assert_summary_equal(planned.summary, json.load(file))
    assert planned.columns == header


def test_a_dict_plans_as_its_file_does():
    from_dict = exmo.plan(FIG3)
    from_file = exmo.plan(EXAMPLES / "ptp2-fig3.yaml")
    assert from_dict.summary == from_file.summary
    for name, column in from_file.table.items():
        np.testing.assert_array_equal(from_dict.table[name], column)
    # numpy values in a dict are taken as their Python numbers
    with_numpy = dict(FIG3, points=np.array(FIG3["points"]))
    assert exmo.plan(with_numpy).summary == from_file.summary


@pytest.mark.parametrize("format", [None, "ros", "json"])
def test_plan_write_writes_what_the_cli_writes(format, tmp_path):
    program = EXAMPLES / "ptp2-fig4.yaml"
    extra = ["--format", format] if format else []
    run_cli("plan", program, "--out", tmp_path / "cli", *extra)
    exmo.plan(program).write(tmp_path / "py", format=format)
    # .exmo-output marks the folder as exmo's own, so that a later run may replace it
    names = [".exmo-output", "setpoints.csv", "summary.json", "report.html"]
    if format:
        names.append("trajectory.yaml" if format == "ros" else "trajectory.json")
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == sorted(names)
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_written_table_reads_back_as_the_table(tmp_path):
    planned = exmo.plan(EXAMPLES / "ptp1-fig1.yaml")
    planned.write(tmp_path)
    header, columns = read_csv(tmp_path / "setpoints.csv")
    assert_columns_match(planned.table, columns, header, SETPOINT_DECIMALS)
    with open(tmp_path / "summary.json") as file:
        assert json.load(file) == planned.summary


def test_current_position_starts_a_ptp2_program(tmp_path):
    program = dict(FIG3, start="current", points=[FIG3["points"][1]])
    current = [1.089781, 1.194685, 1.052883]
    run_path = tmp_path / "start-current.json"
    run_path.write_text(json.dumps(program))
    run_cli("plan", run_path, "--out", tmp_path / "cli", "--current", ",".join(map(str, current)))
    header, columns = read_csv(tmp_path / "cli" / "setpoints.csv")
    planned = exmo.plan(program, current=current)
    assert_columns_match(planned.table, columns, header, SETPOINT_DECIMALS)
    with_units = exmo.plan(program, current=["1089.781 mm", "1194.685 mm", "1052.883 mm"])
    np.testing.assert_allclose(with_units.table["boom"], planned.table["boom"], atol=1e-12)


def test_to_dataframe():
    pandas = pytest.importorskip("pandas")
    planned = exmo.plan(FIG3)
    frame = planned.to_dataframe()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == planned.columns and len(frame) == planned.summary["samples"]


def test_plans_run_in_threads_alike():
    import concurrent.futures

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        plans = list(pool.map(lambda _: exmo.plan(EXAMPLES / "ptp1-fig1.yaml"), range(4)))
    for other in plans[1:]:
        np.testing.assert_array_equal(other.table["x"], plans[0].table["x"])
