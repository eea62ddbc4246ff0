"""Every bad input raises exmo.Error (a ValueError) with its kind, key and line, the message the
CLI prints; nothing crashes the interpreter."""

import json

import numpy as np
import pytest

import exmo
from conftest import EXAMPLES, run_cli

FIG3 = {"machine": "exact", "method": "ptp2", "space": "cylinders",
        "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
        "timing": {"mode": "time_optimal"}}


def cli_error(*args):
    result = run_cli(*args, check=False)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith("exmo: ")
    return result.stderr[len("exmo: "):].strip()


def test_error_is_a_value_error():
    assert issubclass(exmo.Error, ValueError)


def test_a_point_outside_its_stroke_in_a_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("machine: exact\nmethod: ptp2\nspace: cylinders\npoints:\n"
                    "  - [1.089781, 1.194685, 1.052883]\n  - [1.089811, 1.6, 1.084743]\n"
                    "timing: {mode: time_optimal}\n")
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(path)
    error = raised.value
    assert error.key == "points[1]" and error.kind == "value"
    assert error.line == 6 and error.file == str(path)
    assert str(error) == cli_error("plan", path, "--out", tmp_path / "out")


def test_a_dict_names_its_key():
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(dict(FIG3, timing={"mode": "time_optimal", "total_time": "3 s"}))
    assert raised.value.key.startswith("timing") and raised.value.kind in ("key", "value")
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(dict(FIG3, colour="red"))
    assert raised.value.key == "colour" and raised.value.kind == "key"
    missing = dict(FIG3)
    del missing["points"]
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(missing)
    assert raised.value.key == "points"


def test_an_infeasible_program_is_a_limit(tmp_path):
    program = {"machine": "exact", "method": "ptp2", "space": "cylinders",
               "points": FIG3["points"], "timing": {"mode": "proportional", "total_time": "0.1 s"},
               "interpolation": "cubic"}
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(program)
    assert raised.value.infeasible
    path = tmp_path / "fast.json"
    path.write_text(json.dumps(program))
    with pytest.raises(exmo.Error) as from_file:
        exmo.plan(path)
    assert str(from_file.value) == cli_error("plan", path, "--out", tmp_path / "out")


def test_machines_and_files_that_do_not_exist(tmp_path):
    with pytest.raises(exmo.Error) as raised:
        exmo.load_machine("nonesuch")
    assert str(raised.value) == cli_error("machine", "show", "nonesuch")
    with pytest.raises(FileNotFoundError):  # test_package.py has the other OSErrors
        exmo.plan(tmp_path / "missing.yaml")
    with pytest.raises(exmo.Error):
        exmo.plan(dict(FIG3, machine="nonesuch"))
    with pytest.raises(exmo.Error):
        exmo.plan(42)
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(dict(FIG3, points=object()))
    assert raised.value.kind == "syntax"


def test_bad_arguments_to_fk_and_ik():
    machine = exmo.load_machine("exact")
    for call, key in [(lambda: machine.fk(), "fk"),
                      (lambda: machine.fk(cylinders=[1.2, 1.2]), "cylinders"),
                      (lambda: machine.fk(cylinders=[["a", "b", "c"]]), "cylinders"),
                      (lambda: machine.fk(cylinders=[1.2, 1.2, 1.2], joints=[0, 0, 0]), "fk"),
                      (lambda: machine.fk(cylinders=[1.2, np.nan, 1.2]), "cylinders"),
                      (lambda: machine.fk(cylinders=[1.2, 1.2, 1.2], errors="ignore"), "errors"),
                      (lambda: machine.ik([[2.6, -1.1]] * 3, [1.0, 2.0]), "bucket_angle"),
                      (lambda: machine.ik(np.zeros((2, 3)), 0.0), "tip"),
                      (lambda: machine.workspace(1), "samples_per_cylinder")]:
        with pytest.raises(exmo.Error) as raised:
            call()
        assert raised.value.key == key, key
    assert machine.fk(cylinders=np.empty((0, 3)))["tip"].shape == (0, 2)


def test_bad_current_faults_options_and_directories(tmp_path):
    program = dict(FIG3, start="current", points=[FIG3["points"][1]])
    for current in ([1.0, 1.0], ["1 parsec", 1.0, 1.0], 5, [None, 1, 1]):
        with pytest.raises(exmo.Error) as raised:
            exmo.plan(program, current=current)
        assert raised.value.key == "current"
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(FIG3, faults=[{"kind": "valve_stuck", "drive": "shovel", "at": 1}])
    assert raised.value.key == "faults[0].drive" and str(raised.value).startswith(
        "faults[0].drive: unknown drive 'shovel'")
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(FIG3, faults=[5])
    assert raised.value.key == "faults[0]"
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(FIG3, bogus=1)
    assert raised.value.key == "simulation.bogus" and raised.value.kind == "key"
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(FIG3, seed="many")
    assert raised.value.key == "simulation.seed"
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(FIG3, settle_time=-1.0)
    assert raised.value.key == "simulation.settle_time"
    planned = exmo.plan(FIG3)
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(exmo.Error) as raised:
        planned.write(blocker / "sub")
    assert raised.value.key == "directory"
    with pytest.raises(exmo.Error) as raised:
        planned.write(tmp_path / "out", format="xml")
    assert raised.value.key == "format"


def test_a_joint_machine_cannot_be_simulated():
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(EXAMPLES / "urdf" / "ptp2-joints.yaml")
    assert raised.value.kind in ("unsupported", "value")


def test_odd_inputs_raise_errors_not_crashes():
    machine = exmo.load_machine("exact")
    odd = [None, "1.2", [[1.2, 1.2, 1.2], [1.2]], {"a": 1}, np.zeros((2, 3, 1)),
           np.array([[1.2, 1.2, 1.2]], dtype=object), [[1.2, 1.2, complex(1, 1)]], [],
           np.full((1, 3), np.inf), object()]
    for value in odd:
        try:
            machine.fk(cylinders=value, errors="nan")
        except exmo.Error as error:
            assert error.key is not None
    for value in odd:
        try:
            machine.ik(value, value)
        except exmo.Error:
            pass
    for program in [{}, {"machine": None}, {"machine": "exact", "method": 5}, [],
                    {"machine": "exact", "method": "ptp2", "points": "x", "timing": "y"},
                    {"machine": "exact", "method": "cpc"}, {"machine": "exact", "method": "cycle"},
                    {"machine": "exact", "method": "teach_in", "recording": "missing.csv"}]:
        with pytest.raises(exmo.Error):
            exmo.plan(program)
    for machine_name in ("", 5, None):
        with pytest.raises(exmo.Error):
            exmo.load_machine(machine_name)
    # Paths that name no file are Python's FileNotFoundError (test_package.py).
    with pytest.raises(FileNotFoundError):
        exmo.plan("")
    with pytest.raises(FileNotFoundError):
        exmo.load_machine("nonesuch.yaml")
