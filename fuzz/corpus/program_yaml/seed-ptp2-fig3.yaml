# The paper's Fig. 3 on the eXact arm: a straight dig stroke at y = -1.1 m from x = 2.6 m to
# x = 1.6 m (the bucket curling from -1.6 to -2.4 rad), programmed in PTP2 with only its corner
# nodes. Linear interpolation of the cylinder lengths makes the tool's path a curve; the summary
# reports its largest deviation from the straight line (compare ptp2-fig4.yaml).
# Nodes are `exmo ik` of the tip positions.
machine: exact
sample_time: 10 ms
method: ptp2
space: cylinders
points:
  - [1.089781, 1.194685, 1.052883]   # tip (2.6, -1.1), phi -1.6
  - [1.089811, 1.371385, 1.084743]   # tip (1.6, -1.1), phi -2.4
interpolation: linear
timing: {mode: time_optimal}
