# The paper's section 2 work cycle, "tool trajectory realization - travelling - tool trajectory
# realization - travelling ...", digging a trench on the eXact arm. Each station cuts 4 level
# passes from x = 2.6 m towards the machine to 1.6 m, 0.15, 0.30, 0.45 and 0.50 m below the
# ground, every pass a CPC cut holding 0.3 rad (relaxed by eq. (7) far out, where the bucket
# cannot hold it). Between passes the bucket is lifted 0.2 m over the ground, carried out and
# lowered into the next pass. Then the machine travels 1 m back (2 s, the fixture at rest) and
# the next station continues the trench: its passes are the same in the machine frame.
machine: exact
method: cycle
sample_time: 10 ms
kind: trench
depth: 0.5 m
depth_per_pass: 0.15 m
from_x: 2.6 m
to_x: 1.6 m
speed: 0.15 m/s
cutting_angle: 0.3 rad
cutting_angle_step: 0.05 rad
cutting_angle_range: [0.0, 1.2]
clearance: 0.2 m
stations: 3
travel: {distance: 1.0 m, speed: 0.5 m/s}
