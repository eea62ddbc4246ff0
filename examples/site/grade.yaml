# Grading to a design (docs/site.md): the eXact arm digs the formation of design.xml's Subgrade,
# 1.35 m below the boom foot from 1.6 to 2.4 m out, with its 1:2 batter beyond, from the existing
# ground of its Existing surface. Each pass runs from x = 2.7 m towards the machine to 1.5 m, at
# most 0.15 m deeper than the last and never below the design; the last runs along the design,
# through its corners, every pass a CPC cut holding 0.3 rad (relaxed by eq. (7) where the bucket
# cannot hold it). Between passes the bucket is lifted 0.2 m over the existing ground.
machine: exact
method: grade
sample_time: 10 ms
site:
  design: design.xml
  surface: Subgrade
  existing: Existing
  machine: {easting: 5123.4 m, northing: 8765.2 m, elevation: 102.5 m, heading: "63 deg"}
from_x: 2.7 m
to_x: 1.5 m
depth_per_pass: 0.15 m
speed: 0.15 m/s
cutting_angle: 0.3 rad
cutting_angle_step: 0.05 rad
cutting_angle_range: [0.0, 1.2]
clearance: 0.2 m
