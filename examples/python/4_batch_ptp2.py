"""4: a batch of 1,000 random PTP2 programs (three nodes in the exact machine's strokes, timed
time-optimally), planned in threads, with timing figures.

    PYTHONPATH=build/python python3 examples/python/4_batch_ptp2.py [COUNT]
"""

import concurrent.futures
import os
import sys
import time

import numpy as np

import exmo

count = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
machine = exmo.load_machine("exact")
low = np.array([r[0] for r in machine.limits["cylinders"].values()])
high = np.array([r[1] for r in machine.limits["cylinders"].values()])
rng = np.random.default_rng(7)


def program(nodes):
    return {"machine": "exact", "method": "ptp2", "space": "cylinders",
            "points": nodes.tolist(), "interpolation": "linear",
            "timing": {"mode": "time_optimal"}}


programs = [program(low + (high - low) * (0.05 + 0.9 * rng.random((3, 3)))) for _ in range(count)]


def plan(p):
    try:
        return exmo.plan(p)
    except exmo.Error as error:  # a program the limits refuse, by its key
        return error


start = time.perf_counter()
serial = [plan(p) for p in programs]
serial_time = time.perf_counter() - start
workers = os.cpu_count() or 1
start = time.perf_counter()
with concurrent.futures.ThreadPoolExecutor(workers) as pool:
    threaded = list(pool.map(plan, programs))
threaded_time = time.perf_counter() - start

plans = [p for p in serial if isinstance(p, exmo.Plan)]
durations = np.array([p.summary["duration"] for p in plans])
samples = sum(p.summary["samples"] for p in plans)
print(f"{len(plans)} of {count} programs planned, {count - len(plans)} refused")
print(f"motions {durations.min():.2f} to {durations.max():.2f} s, {samples:,} set points")
print(f"one thread: {serial_time:.2f} s, {serial_time / count * 1e3:.2f} ms per program")
print(f"{workers} threads: {threaded_time:.2f} s, {threaded_time / count * 1e3:.2f} ms per "
      f"program (the GIL is released while planning)")
assert all(type(a) is type(b) for a, b in zip(serial, threaded))
assert len(plans) > 0.9 * count
