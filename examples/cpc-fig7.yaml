# The paper's Fig. 7-8 on the eXact arm: CPC along a horizontal straight cut (the paper's y = 0;
# here a line 0.2 m below the ground, y = -1.157 m) from x = 2.7 m towards the machine, holding
# cutting angle 0.3 rad. Far out that angle cannot be held (beyond x = 2.397 m the point is out
# of reach at it, from 2.302 to 2.397 m the arm cylinder would be below its minimum; not the
# bucket cylinder, as the paper has it), so eq. (7) changes it by steps of 0.05 rad inside
# [0, 1.2] rad; the summary says where and by how much. The cycle is closed out of the soil:
# the tip lifted 0.1 m over the cut, carried back above it and lowered to the start.
machine: exact
method: cpc
sample_time: 10 ms
path: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}
speed: 0.15
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0.0, 1.2]
close_cycle: true
