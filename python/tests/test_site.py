"""exmo.site_profile: the design profile of a LandXML surface against `exmo site profile --json`
and the known answers of the hand-made plane and bench, with units and errors."""

import math

import numpy as np
import pytest

import exmo
from conftest import SOURCE_DIR, cli_json

DATA = SOURCE_DIR / "tests" / "data" / "landxml"


def test_site_profile_matches_the_cli():
    design = DATA / "two_surfaces.xml"
    profile = exmo.site_profile(design, "Subgrade", existing="Existing", easting=1000,
                                northing="2005 m", elevation=101.0, heading="90 deg", step=0.5)
    stations = cli_json("site", "profile", design, "--surface", "Subgrade", "--existing",
                        "Existing", "--easting", "1000", "--northing", "2005", "--elevation",
                        "101", "--heading", "90 deg", "--step", "0.5")["stations"]
    assert len(profile["x"]) == len(stations) == 41
    np.testing.assert_allclose(profile["x"], [s["x"] for s in stations], atol=1e-12)
    np.testing.assert_allclose(profile["design"], [s["design"] for s in stations], atol=1e-12)
    np.testing.assert_allclose(profile["existing"], [s["existing"] for s in stations],
                               atol=1e-12)
    # The 10 % slope from y = -1 at x = 0, its drop at x = 8 to 9 and the bench at -2.8.
    assert profile["design"][8] == pytest.approx(-1.4, abs=1e-12)
    assert profile["design"][-1] == pytest.approx(-2.8, abs=1e-12)


def test_a_gap_is_nan_and_units_are_read():
    profile = exmo.site_profile(str(DATA / "gap.xml"), "Subgrade", easting="3280.8398950131 ft",
                                northing=2005, elevation="100000 mm", heading=math.pi / 2,
                                from_x="7 m", to_x=13, step="100 cm")
    np.testing.assert_allclose(profile["x"], [7, 8, 9, 10, 11, 12, 13], atol=1e-9)
    design = profile["design"]
    assert np.isnan(design[2:5]).all()
    np.testing.assert_allclose(design[[0, 1, 5, 6]], [-0.35, -0.4, -0.6, -0.65], atol=1e-6)
    assert np.isnan(profile["existing"]).all()


def test_errors_name_the_argument_and_the_file():
    with pytest.raises(exmo.Error, match=r"no Surface named 'Subgrad' \(its surfaces: "
                                         r"'Subgrade', 'Existing'\)") as caught:
        exmo.site_profile(DATA / "two_surfaces.xml", "Subgrad", easting=1000, northing=2005,
                          elevation=101, heading=0)
    assert caught.value.file == str(DATA / "two_surfaces.xml")
    with pytest.raises(exmo.Error, match="heading: unknown unit 'kg'") as caught:
        exmo.site_profile(DATA / "gap.xml", "Subgrade", easting=1000, northing=2005,
                          elevation=101, heading="3 kg")
    assert caught.value.key == "heading"
    with pytest.raises(FileNotFoundError):
        exmo.site_profile(DATA / "absent.xml", "Subgrade", easting=0, northing=0, elevation=0,
                          heading=0)


def test_plan_a_grade_dict_to_the_design():
    program = {"machine": "exact", "method": "grade",
               "site": {"design": str(SOURCE_DIR / "examples" / "site" / "design.xml"),
                        "surface": "Subgrade", "existing": "Existing",
                        "machine": {"easting": "5123.4 m", "northing": "8765.2 m",
                                    "elevation": "102.5 m", "heading": "63 deg"}},
               "from_x": "2.7 m", "to_x": "1.5 m", "depth_per_pass": "0.15 m",
               "speed": "0.15 m/s", "cutting_angle": 0.3, "cutting_angle_step": 0.05,
               "cutting_angle_range": [0.0, 1.2]}
    plan = exmo.plan(program)
    grade = plan.summary["grade"]
    assert plan.summary["method"] == "grade"
    assert 0.0 <= grade["overdig_max"] <= grade["grade_tolerance"] == 0.005
    assert grade["final_pass"]["deviation_max"] <= 0.005
    assert len(grade["pass_areas"]) == 3
    # The file's plan, read relative to the program file, is the same.
    np.testing.assert_array_equal(plan.table["boom"],
                                  exmo.plan(SOURCE_DIR / "examples" / "site" / "grade.yaml")
                                  .table["boom"])
    with pytest.raises(exmo.Error, match="site.surface: the design from x = .* is out of reach"):
        exmo.plan(dict(program, from_x="4.4 m"))
