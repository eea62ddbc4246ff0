# The paper's Fig. 7-8 on the eXact arm: CPC along a horizontal straight cut (the paper's y = 0;
# here a line 0.2 m below the ground, y = -1.157 m) from x = 2.7 m towards the machine, holding
# cutting angle 0.3 rad. Far out the bucket cannot take that angle (its cylinder reaches a
# stroke end, the paper's finding), so eq. (7) changes it by steps of 0.05 rad inside
# [0, 1.2] rad; the summary says where and by how much. The cycle is closed by a cosine run of
# every cylinder back to its initial length.
machine: exact
method: cpc
sample_time: 10 ms
path: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}
speed: 0.15
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0, 1000]
close_cycle: true
