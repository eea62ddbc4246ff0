"""Timing of the Python binding (docs/performance.md "Python binding"): fk and ik per
configuration over a million configurations, and the binding's overhead over the C++ read and
plan of a 20 s plan.

    make build && PYTHONPATH=build/python python3 bench/python/bench_binding.py
"""

import json
import pathlib
import time

import numpy as np

import exmo
from exmo import _exmo

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPEATS = 7


def best(call, repeats=REPEATS):
    """The fastest of `repeats` runs, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


machine = exmo.load_machine("exact")
low = np.array([r[0] for r in machine.limits["cylinders"].values()])
high = np.array([r[1] for r in machine.limits["cylinders"].values()])
n = 1_000_000
cylinders = low + (high - low) * np.random.default_rng(1).random((n, 3))
poses = machine.fk(cylinders=cylinders)
fk = best(lambda: machine.fk(cylinders=cylinders))
ik = best(lambda: machine.ik(poses["tip"], poses["bucket_angle"]))
print(f"fk: {fk / n * 1e9:.0f} ns per configuration ({n / fk / 1e6:.2f} M/s), {n:,} per call")
print(f"ik: {ik / n * 1e9:.0f} ns per configuration ({n / ik / 1e6:.2f} M/s), {n:,} per call")

# A 20 s PTP2 plan (Fig. 3's stroke and back, cubic, trapezoid timing), and the paper's 22 s
# PTP1 program of Fig. 1: exmo.plan from a dict (JSON text, read, planned, the table's columns
# as numpy arrays) against the same read and plan in C++ alone.
ptp2 = {"machine": "exact", "method": "ptp2", "space": "cylinders",
        "points": [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743],
                   [1.089781, 1.194685, 1.052883]],
        "interpolation": "cubic", "timing": {"mode": "trapezoid", "total_time": "20 s"}}
ptp1 = {"machine": "exact", "method": "ptp1", "sample_time": "10 ms", "total_time": "22 s",
        "points": [{"x": x, "y": y, "speed": r, "heading": g, "cutting_angle": f}
                   for x, y, r, g, f in [(2.60, -0.30, 0.576, -2.1, 0.1),
                                         (2.30, -0.90, 0.576, -2.1, 0.1),
                                         (2.24, -1.02, 0.02, -2.1, 0.1),
                                         (2.20, -1.10, 0.01, 3.1416, 0.9),
                                         (2.10, -1.10, 0.2, 3.1416, 0.9),
                                         (1.60, -1.10, 0.2, 3.1416, 0.9),
                                         (1.50, -1.10, 0.01, 0.63, 3.41),
                                         (2.60, -0.30, 0.3, 0.63, -2.63)]]}


def plan_and_table(program, repeats):
    for _ in range(repeats):
        exmo.plan(program).table


for name, program in (("ptp2 trapezoid 20 s", ptp2), ("ptp1 fig1 22 s", ptp1)):
    source = _exmo._Source(json.dumps(program), True, ".")
    inner = 20
    cpp, python = [], []
    for _ in range(3 * REPEATS):  # interleaved, so that both see the same load
        cpp.append(_exmo._time_plan(source, inner))
        python.append(best(lambda: plan_and_table(program, inner), 1) / inner)
    cpp, python = min(cpp), min(python)
    samples = exmo.plan(program).summary["samples"]
    print(f"plan {name} ({samples} set points): C++ read + plan {cpp * 1e3:.3f} ms, "
          f"exmo.plan(dict).table {python * 1e3:.3f} ms, overhead {100 * (python / cpp - 1):+.1f} %")
    # The binding's own work, each part timed alone (less noisy than the difference above): the
    # dict as JSON text, the call into C++ and back with its Plan, the table's columns.
    core = _exmo._plan(source)
    many = 200
    own = (best(lambda: [exmo._source(program) for _ in range(many)]) / many
           + best(lambda: [exmo.Plan(core).table for _ in range(many)]) / many)
    print(f"  binding's own work {own * 1e6:.0f} us per plan, {100 * own / cpp:.1f} % of C++")
