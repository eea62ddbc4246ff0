machine: exact
method: ptp2
space: cylinders
points:
  - [1.089781, 1.194685, 1.052883]
  - [1.089811, 1.371385, 1.084743]
timing: {mode: proportional, total_time: 36000 s}
