# The cut of cpc-fig7.yaml timed by the paper's "minimization of the functional" (section 3):
# the tip as fast along the line as the cylinders' speed, acceleration and pump limits allow,
# with the cutting angle held (and changed by eq. (7) far out) as at constant speed. The
# summary's timing says time_optimal. The cycle is closed out of the soil.
machine: exact
method: cpc
sample_time: 10 ms
path: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}
timing: {mode: time_optimal}
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0.0, 1.2]
close_cycle: true
