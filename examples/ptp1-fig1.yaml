# The paper's Fig. 1-2 on the eXact arm: PTP1, a triangular tool path programmed by nodal
# points (x, y, speed r, heading g, cutting angle f). The paper's node values (r = 0.576 m/s,
# g = -2.1 rad, f = 0.1 rad) are kept where they fit; extra nodes slow the tool where the
# motion turns from (near) vertical to horizontal and back, as in the paper. Speeds are
# conventional: all are scaled together so that the motion takes total_time. The cutting angle
# f is referred to the direction of motion, as in the paper; through a corner the bucket turns
# with the path (at a corner node f is taken halfway round the turn).
machine: exact
method: ptp1
sample_time: 10 ms
total_time: 22 s
points:
  - {x: 2.60, y: -0.30, speed: 0.576, heading: -2.03, cutting_angle: 0.03}  # start, down and back
  - {x: 2.30, y: -0.90, speed: 0.576, heading: -2.03, cutting_angle: 0.03}
  - {x: 2.24, y: -1.02, speed: 0.02, heading: -2.03, cutting_angle: 0.03}   # slowing for the turn
  - {x: 2.20, y: -1.10, speed: 0.01, heading: -2.59, cutting_angle: 0.35}   # corner: now horizontal
  - {x: 2.10, y: -1.10, speed: 0.2, heading: 3.1416, cutting_angle: 0.9}    # the cut
  - {x: 1.60, y: -1.10, speed: 0.2, heading: 3.1416, cutting_angle: 0.9}
  - {x: 1.50, y: -1.10, speed: 0.01, heading: 1.89, cutting_angle: 0.9}     # corner: back up
  - {x: 2.60, y: -0.30, speed: 0.3, heading: 0.63, cutting_angle: -2.63}    # back to the start
