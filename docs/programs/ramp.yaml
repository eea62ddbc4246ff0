# docs/planning.md's validator example: PTP2 through 2 linear nodes, timed proportionally in 2 s,
# so the table starts and ends at speed, which the validator refuses.
machine: exact
method: ptp2
space: cylinders
interpolation: linear
points:
  - [1.00, 1.20, 1.00]
  - [1.10, 1.30, 1.05]
timing: {mode: proportional, total_time: 2 s}
