"""Machine: vectorized fk/ik against the scalar C++ (the CLI's fk/ik and known answers), the
limits and workspace against `exmo machine show`, and an imported URDF machine."""


import numpy as np
import pytest

import exmo
from conftest import EXAMPLES, cli_json, counted_while, run_cli


@pytest.fixture(scope="module")
def exact():
    return exmo.load_machine("exact")


def random_cylinders(machine, n, seed=1):
    rng = np.random.default_rng(seed)
    limits = machine.limits["cylinders"]
    low = np.array([limits[d][0] for d in ("boom", "arm", "bucket")])
    high = np.array([limits[d][1] for d in ("boom", "arm", "bucket")])
    return low + (high - low) * rng.random((n, 3))


def test_known_answer_at_cylinders_1_2(exact):
    pose = exact.fk(cylinders=[1.2, 1.2, 1.2])
    np.testing.assert_allclose(pose["tip"], [2.207879, 0.127090], atol=5e-7)
    assert pose["bucket_angle"] == pytest.approx(-2.340554837688327, abs=1e-12)
    np.testing.assert_allclose(pose["joints"],
                               [0.5717576651484716, -1.1513160190060097, -1.7609964838307892],
                               atol=1e-12)
    assert pose["cylinders"].shape == (3,) and pose["tip"].shape == (2,)
    assert isinstance(pose["bucket_angle"], float)


def test_fk_matches_the_cli_row_by_row(exact):
    cylinders = random_cylinders(exact, 6)
    poses = exact.fk(cylinders=cylinders)
    assert poses["cylinders"].shape == (6, 3) and poses["joints"].shape == (6, 3)
    assert poses["tip"].shape == (6, 2) and poses["bucket_angle"].shape == (6,)
    for i, row in enumerate(cylinders):
        expected = cli_json("fk", "--machine", "exact", "--cylinders", ",".join(map(repr, row)))
        np.testing.assert_allclose(poses["joints"][i], expected["joints"], atol=1e-12)
        np.testing.assert_allclose(poses["tip"][i], expected["tip"], atol=1e-12)
        assert poses["bucket_angle"][i] == pytest.approx(expected["bucket_angle"], abs=1e-12)
    from_joints = exact.fk(joints=poses["joints"])
    np.testing.assert_allclose(from_joints["cylinders"], cylinders, atol=1e-9)
    expected = cli_json("fk", "--machine", "exact", "--joints", "0.5,-70 deg,-1.2")
    np.testing.assert_allclose(exact.fk(joints=[0.5, np.radians(-70), -1.2])["cylinders"],
                               expected["cylinders"], atol=1e-12)


def test_ik_matches_the_cli_and_inverts_fk(exact):
    expected = cli_json("ik", "--machine", "exact", "--tip", "2.65,-0.3", "--bucket-angle", "-2")
    pose = exact.ik([2.65, -0.3], -2.0)
    np.testing.assert_allclose(pose["cylinders"], expected["cylinders"], atol=1e-12)
    np.testing.assert_allclose(pose["joints"], expected["joints"], atol=1e-12)
    cylinders = random_cylinders(exact, 10000, seed=2)
    poses = exact.fk(cylinders=cylinders)
    back = exact.ik(poses["tip"], poses["bucket_angle"])
    np.testing.assert_allclose(back["cylinders"], cylinders, atol=1e-8)
    # one bucket angle for every tip
    same = exact.ik([[2.65, -0.3]] * 3, -2.0)
    assert same["bucket_angle"].tolist() == [-2.0, -2.0, -2.0]


def test_unreachable_row_raises_naming_it_or_gives_nan(exact):
    tips = np.array([[2.65, -0.3], [2.6, -1.1], [5.0, 0.0], [2.2, -1.1]])
    with pytest.raises(exmo.Error) as raised:
        exact.ik(tips, -2.0)
    assert raised.value.key == "tip[2]"
    assert raised.value.kind == "unreachable"
    assert "row 2" in str(raised.value) and "out of reach" in str(raised.value)
    poses = exact.ik(tips, -2.0, errors="nan")
    assert np.isnan(poses["cylinders"][2]).all() and np.isnan(poses["tip"][2]).all()
    assert np.isfinite(np.delete(poses["cylinders"], 2, axis=0)).all()
    with pytest.raises(exmo.Error) as raised:
        exact.fk(cylinders=[[1.2, 1.2, 1.2], [1.2, 9.0, 1.2]])
    assert raised.value.key == "cylinders[1]" and raised.value.value == 9.0
    assert np.isnan(exact.fk(cylinders=[[1.2, 1.2, 1.2], [1.2, 9.0, 1.2]],
                             errors="nan")["joints"][1]).all()


def test_limits_and_workspace_match_machine_show(exact):
    shown = cli_json("machine", "show", "exact")
    limits = exact.limits
    for drive in ("boom", "arm", "bucket"):
        assert limits["cylinders"][drive] == (shown["cylinders"][drive]["min_length"],
                                              shown["cylinders"][drive]["max_length"])
        assert limits["joints"][drive] == (shown["joints"][drive]["min"],
                                           shown["joints"][drive]["max"])
    assert limits["pump_flow"] == shown["hydraulics"]["pump_flow"]
    assert list(limits["max_speed"].values()) == shown["hydraulics"]["max_speed"]
    workspace = exact.workspace()
    for key in ("max_reach", "max_x", "min_y", "max_y", "max_depth_below_ground"):
        assert workspace[key] == pytest.approx(shown["reach"][key], abs=1e-12)
    assert workspace["bucket_angle"] == pytest.approx(
        (shown["bucket_angle"]["min"], shown["bucket_angle"]["max"]), abs=1e-12)
    intervals = exact.bucket_angles(2.65, -0.3)
    assert any(low <= -2.0 <= high for low, high in intervals)
    assert exact.bucket_angles(9.0, 0.0) == []
    assert exact.name == shown["name"] and exact.coordinates == "cylinders"
    assert "exact" in exmo.preset_names()


def test_imported_urdf_machine_takes_and_gives_urdf_joint_positions():
    path = EXAMPLES / "urdf" / "excavator.yaml"
    machine = exmo.load_machine(path)
    assert machine.coordinates == "joints" and machine.limits["cylinders"] is None
    assert machine.joint_values == "urdf"
    # As the command line: the URDF's joint positions q, with the URDF's own limits.
    shown = cli_json("machine", "show", str(path), "--json")["joints"]
    for drive in ("boom", "arm", "bucket"):
        assert machine.limits["joints"][drive] == pytest.approx(
            (shown[drive]["urdf_min"], shown[drive]["urdf_max"]), abs=1e-12)
    rng = np.random.default_rng(3)
    low = np.array([machine.limits["joints"][d][0] for d in ("boom", "arm", "bucket")])
    high = np.array([machine.limits["joints"][d][1] for d in ("boom", "arm", "bucket")])
    q = low + (high - low) * rng.random((5, 3))
    poses = machine.fk(joints=q)
    assert "cylinders" not in poses
    np.testing.assert_allclose(poses["joints"], q, atol=1e-12)
    for i, row in enumerate(q):
        expected = cli_json("fk", "--machine", str(path), "--joints", ",".join(map(repr, row)))
        np.testing.assert_allclose(poses["tip"][i], expected["tip"], atol=1e-12)
        assert poses["bucket_angle"][i] == pytest.approx(expected["bucket_angle"], abs=1e-12)
    back = machine.ik(poses["tip"], poses["bucket_angle"])
    np.testing.assert_allclose(back["joints"], q, atol=1e-9)
    # A q outside the URDF's limits is named by the URDF's joint, as the command line names it.
    outside = [high[0] + 0.1, q[0][1], q[0][2]]
    cli = run_cli("fk", "--machine", str(path), "--joints", ",".join(map(repr, outside)), check=False)
    with pytest.raises(exmo.Error) as raised:
        machine.fk(joints=outside)
    assert raised.value.kind == "unreachable" and raised.value.key == "joints"
    assert cli.stderr == "exmo: --" + str(raised.value) + "\n"
    assert str(raised.value).startswith("joints: boom_joint ")
    with pytest.raises(exmo.Error) as raised:
        machine.fk(cylinders=[1.0, 1.0, 1.0])
    assert raised.value.kind == "unsupported" and raised.value.key == "cylinders"


def test_a_native_machine_keeps_exmos_joint_angles(exact):
    assert exact.joint_values == "angles"
    theta = [0.5, np.radians(-70), -1.2]
    np.testing.assert_array_equal(exact.fk(joints=theta)["joints"], theta)


def test_the_gil_is_released_during_fk(exact):
    cylinders = random_cylinders(exact, 500_000, seed=3)
    _, during = counted_while(lambda: exact.fk(cylinders=cylinders))
    assert during > 0
