# CPC along a polyline that turns: a drag along the cut's floor (y = -1.157 m) that turns up
# towards the machine by 27.6 degrees at x = 1.9 m, holding cutting angle 0.3 rad, timed
# time-optimally. The corner is rounded within 20 mm of its vertex; through it the bucket turns
# from one direction to the next by a smoothstep, and the cutting angle departs from 0.3 rad by
# up to 0.045 rad there (the summary says so). A smaller node_tolerance makes a sharper and
# slower corner: the bucket turns by the whole corner over the rounded stretch.
machine: exact
method: cpc
sample_time: 10 ms
path: {type: polyline, points: [[2.2, -1.157], [1.9, -1.157], [1.6, -1.0]]}
timing: {mode: time_optimal}
cutting_angle: 0.3
node_tolerance: 20 mm
