"""The package as Python users expect it (issue 28, item 6): a version, readable reprs, a
namespace of exmo's own names, OSErrors for files, dict programs placed by their key paths, and
quantities with units wherever the CLI takes them."""

import re

import numpy as np
import pytest

import exmo
from conftest import EXAMPLES, SOURCE_DIR, cli_json, project_version, run_cli

FIG3 = {"machine": "exact", "method": "ptp2", "space": "cylinders",
        "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
        "timing": {"mode": "time_optimal"}}


def test_version_is_the_projects():
    assert exmo.__version__ == project_version()
    assert run_cli("--version").stdout.split() == ["exmo", exmo.__version__]


def test_the_namespace_is_exmos_api():
    public = [name for name in dir(exmo) if not name.startswith("_")]
    assert public == sorted(exmo.__all__)
    for name in ("Any", "json", "os", "functools", "annotations", "Optional"):
        assert not hasattr(exmo, name), name
    assert all(hasattr(exmo, name) for name in exmo.__all__)


def test_machine_repr():
    assert repr(exmo.load_machine("exact")) == \
        "<exmo.Machine 'eXact arm': 3 cylinders, pump 40 l/min, exact.yaml>"
    urdf = exmo.load_machine(EXAMPLES / "urdf" / "excavator.yaml")
    assert re.fullmatch(r"<exmo\.Machine '\w+': 3 joints in URDF positions, excavator\.yaml>",
                        repr(urdf)), repr(urdf)


def test_plan_repr():
    plan = exmo.plan(EXAMPLES / "ptp1-fig1.yaml")
    s = plan.summary
    assert repr(plan) == (f"<exmo.Plan {s['method']} on {s['machine']}: {s['duration']:.3f} s, "
                          f"{s['samples']} set points>")
    assert len(plan.table["t"]) == s["samples"]
    assert repr(exmo.simulate(FIG3)).startswith("<exmo.Simulation of <exmo.Plan ptp2 on eXact arm: ")


def test_a_file_that_cannot_be_opened_is_an_os_error(tmp_path):
    missing = tmp_path / "missing.yaml"
    for call in (lambda: exmo.plan(missing), lambda: exmo.plan(str(missing)),
                 lambda: exmo.simulate(missing), lambda: exmo.load_machine(missing),
                 lambda: exmo.Machine(str(missing))):
        with pytest.raises(FileNotFoundError) as raised:
            call()
        assert raised.value.filename == str(missing)
        assert not isinstance(raised.value, exmo.Error)
    with pytest.raises(IsADirectoryError):
        exmo.plan(tmp_path)
    # An unknown preset is not a file: it stays exmo's error, with the presets' names.
    with pytest.raises(exmo.Error, match="unknown machine 'nonesuch'"):
        exmo.load_machine("nonesuch")


def test_a_dict_program_is_placed_by_its_key_path(tmp_path):
    bad = dict(FIG3, points=[FIG3["points"][0], [1.089811, 1.6, 1.084743]])
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(bad)
    error = raised.value
    assert str(error).startswith("program: points[1]: "), str(error)
    assert error.key == "points[1]" and error.file == "program" and error.line is None
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(dict(FIG3, timing={"mode": "time_optimal", "speed": "fast"}))
    assert re.match(r"program: timing\.speed: ", str(raised.value)), str(raised.value)
    with pytest.raises(exmo.Error) as raised:
        exmo.simulate(dict(FIG3, colour="red"))
    assert str(raised.value).startswith("program: colour: ") and raised.value.line is None
    # The same program in a file keeps its file and line.
    path = tmp_path / "bad.json"
    path.write_text('{"machine": "exact", "method": "ptp2", "space": "cylinders",\n'
                    ' "points": [[1.089781, 1.194685, 1.052883],\n'
                    '            [1.089811, 1.6, 1.084743]],\n'
                    ' "timing": {"mode": "time_optimal"}}\n')
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(path)
    assert raised.value.line == 3 and str(raised.value).startswith(f"{path}:3: points[1]: ")
    # A machine file that a dict names keeps its own line, inside the dict's key.
    machine = tmp_path / "broken.yaml"
    machine.write_text((SOURCE_DIR / "machines" / "exact.yaml").read_text()
                       .replace('pump_flow: "40 l/min"', 'pump_flow: "40 parsec"', 1))
    with pytest.raises(exmo.Error) as raised:
        exmo.plan(dict(FIG3, machine=str(machine)))
    assert str(raised.value).startswith(
        f"program: machine: {machine}:21: hydraulics.pump_flow: "), str(raised.value)


def test_joints_and_cylinders_with_units():
    exact = exmo.load_machine("exact")
    degrees = exact.fk(joints=["30 deg", "-70 deg", "-60 deg"])
    radians = exact.fk(joints=np.radians([30.0, -70.0, -60.0]))
    for key in ("cylinders", "joints", "tip"):
        np.testing.assert_allclose(degrees[key], radians[key], rtol=0, atol=1e-12)
    expected = cli_json("fk", "--machine", "exact", "--joints", "30 deg,-70 deg,-60 deg")
    np.testing.assert_allclose(degrees["cylinders"], expected["cylinders"], atol=1e-12)
    mixed = exact.fk(cylinders=[["1200 mm", "1.2 m", 1.2], ("120 cm", 1.3, "1250 mm")])
    np.testing.assert_allclose(mixed["cylinders"], [[1.2, 1.2, 1.2], [1.2, 1.3, 1.25]],
                               rtol=0, atol=1e-12)
    pose = exact.ik(["2207.879 mm", "127.090 mm"], "-134.1031 deg")
    np.testing.assert_allclose(pose["cylinders"], [1.2, 1.2, 1.2], atol=2e-5)
    tips = exact.ik([["2207.879 mm", "127.090 mm"], [2.207879, 0.12709]],
                    ["-134.1031 deg", -2.340554838])
    np.testing.assert_allclose(tips["cylinders"], [[1.2] * 3] * 2, atol=2e-5)


def test_a_bad_unit_names_its_argument():
    exact = exmo.load_machine("exact")
    for call, key, dimension in [
            (lambda: exact.fk(joints=["30 parsec", 0, 0]), "joints", "angle"),
            (lambda: exact.fk(cylinders=["1.2 s", 1.2, 1.2]), "cylinders", "length"),
            (lambda: exact.ik(["2 m", "0.1 deg"], 0.0), "tip", "length"),
            (lambda: exact.ik([2.2, 0.1], "-2 m"), "bucket_angle", "angle")]:
        with pytest.raises(exmo.Error) as raised:
            call()
        assert raised.value.key == key and str(raised.value).startswith(f"{key}: ")
        assert dimension in str(raised.value), str(raised.value)
