"""3: a simulation with a fault — the PTP1 program of Fig. 1 run closed loop under the paper's
PI control while the bucket's valve sticks at 3 s; the controller detects it and stops.

    PYTHONPATH=build/python python3 examples/python/3_simulate_fault.py [OUT_DIR]
"""

import pathlib
import sys

import numpy as np

import exmo

ROOT = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python") / "fault-sim"

run = exmo.simulate(ROOT / "examples" / "ptp1-fig1.yaml",
                    faults=[{"kind": "valve_stuck", "drive": "bucket", "at": "3 s"}])
tracking = run.tracking
for event in run.events:
    print(f"{event['time']:8.3f} s  {event['kind']}: {event['detail']}")
error = np.abs(tracking["bucket_set"] - tracking["bucket"])
print(f"bucket tracking error up to {error.max() * 1e3:.1f} mm; "
      f"stopped at {run.metrics['stop_time']} s")
assert any(event["kind"] == "stop" for event in run.events)
run.write(out)
print("->", out / "tracking.csv", out / "metrics.json")
