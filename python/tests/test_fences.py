"""Fences in a dict program: the same keys as a program file (docs/fences.md), the closest
approaches in the summary, and a crossing refused as exmo.Error naming the fence."""

import pytest

import exmo

MOTION = {
    "machine": "exact",
    "method": "ptp2",
    "space": "cylinders",
    "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]],
    "interpolation": "linear",
    "timing": {"mode": "time_optimal"},
}


def lowest_teeth():
    planned = exmo.plan(MOTION)
    return float(planned.table["y"].min())


def test_a_clear_fence_gives_its_closest_approach():
    floor = lowest_teeth() - 0.05
    planned = exmo.plan({**MOTION, "fences": [{"type": "floor", "y": f"{floor * 1000:.3f} mm"}],
                         "guard": ["teeth"]})
    (approach,) = planned.summary["fences"]
    assert approach["fence"] == 0 and approach["part"] == "teeth"
    assert approach["clearance"] == pytest.approx(0.05, abs=1e-4)


def test_a_crossed_fence_is_refused_naming_it():
    floor = lowest_teeth() + 0.01
    with pytest.raises(exmo.Error) as raised:
        exmo.plan({**MOTION, "fences": [{"type": "floor", "y": floor}], "guard": ["teeth"]})
    assert raised.value.kind == "limit"
    assert "fences[0] (floor at y = " in str(raised.value)
    assert "the teeth goes 0.010 m below it" in str(raised.value)


def test_a_bad_fence_names_its_key():
    with pytest.raises(exmo.Error) as raised:
        exmo.plan({**MOTION, "fences": [{"type": "roof", "y": 1.0}]})
    assert raised.value.key == "fences[0].type"
