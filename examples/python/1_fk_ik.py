"""1: forward and inverse kinematics on arrays of configurations (docs/python.md).

    PYTHONPATH=build/python python3 examples/python/1_fk_ik.py
"""

import time

import numpy as np

import exmo

machine = exmo.load_machine("exact")
print(machine.name, machine.limits["cylinders"])

# One configuration: the README's worked fk.
pose = machine.fk(cylinders=[1.2, 1.2, 1.2])
print("tip", pose["tip"], "bucket angle", pose["bucket_angle"])

# A million random configurations over the strokes, forward then back.
rng = np.random.default_rng(1)
low = np.array([r[0] for r in machine.limits["cylinders"].values()])
high = np.array([r[1] for r in machine.limits["cylinders"].values()])
cylinders = low + (high - low) * rng.random((1_000_000, 3))

start = time.perf_counter()
poses = machine.fk(cylinders=cylinders)
fk_time = time.perf_counter() - start
start = time.perf_counter()
back = machine.ik(poses["tip"], poses["bucket_angle"])
ik_time = time.perf_counter() - start
print(f"fk {len(cylinders) / fk_time:,.0f} configurations/s, "
      f"ik {len(cylinders) / ik_time:,.0f} configurations/s")
print("largest round-trip error", np.abs(back["cylinders"] - cylinders).max(), "m")
assert np.abs(back["cylinders"] - cylinders).max() < 1e-8

# Tips along a line at one bucket angle; those out of reach come back as NaN rows.
tips = np.column_stack([np.linspace(1.0, 5.0, 9), np.full(9, -0.5)])
line = machine.ik(tips, -2.0, errors="nan")
for tip, lengths in zip(tips, line["cylinders"]):
    print(f"  tip {tip}: cylinders {lengths}")
try:
    machine.ik(tips, -2.0)
except exmo.Error as error:
    print("unreachable:", error.key, "-", error)
