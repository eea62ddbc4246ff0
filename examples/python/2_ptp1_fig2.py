"""2: the paper's Fig. 2 — the PTP1 program of Fig. 1 (examples/ptp1-fig1.yaml) planned, its
set points and tool path plotted with matplotlib into a PNG.

    PYTHONPATH=build/python python3 examples/python/2_ptp1_fig2.py [OUT_DIR]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import exmo  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)

plan = exmo.plan(ROOT / "examples" / "ptp1-fig1.yaml")
table = plan.table
print(plan)

figure, (lengths, speeds, path) = plt.subplots(3, 1, figsize=(8, 10))
for drive in ("boom", "arm", "bucket"):
    lengths.plot(table["t"], table[drive], label=drive)
    speeds.plot(table["t"], table[drive + "_v"], label=drive)
lengths.set(ylabel="cylinder length [m]", title="PTP1, Fig. 1-2: set points")
speeds.set(xlabel="t [s]", ylabel="cylinder speed [m/s]")
lengths.legend()
path.plot(table["x"], table["y"])
path.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="tool path")
figure.tight_layout()
png = out / "ptp1-fig2.png"
figure.savefig(png, dpi=100)
print("->", png)
