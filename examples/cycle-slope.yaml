# The paper's section 2 work cycle forming a slope on the eXact arm. The machine stands at the
# crest, at x = 1.5 m, where the face meets the ground; the face falls away from it at 1:3
# (18.4 deg). Each station cuts 3 passes parallel to the face, 0.1, 0.2 and 0.3 m below it,
# dragged up the face from x = 2.3 m to the crest, holding 0.3 rad where the bucket can. Then the
# machine travels 1.5 m (3 s, the fixture at rest) to the next stretch of face, which is the same
# in the machine frame. The bucket is held 0.3 m over the face between passes.
machine: exact
method: cycle
kind: slope
grade: "-1:3"
depth: 0.3 m
depth_per_pass: 0.1 m
from_x: 2.3 m
to_x: 1.5 m
speed: 0.15 m/s
cutting_angle: 0.3 rad
cutting_angle_step: 0.05 rad
cutting_angle_range: [0.0, 1.2]
clearance: 0.3 m
stations: 2
travel: {distance: 1.5 m, speed: 0.5 m/s}
