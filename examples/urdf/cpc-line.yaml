# CPC on the URDF-imported excavator (examples/urdf/excavator.yaml, made by
# `exmo machine import-urdf examples/urdf/excavator.urdf --max-acceleration 0.8,1.0,1.5`): a
# horizontal cut 0.2 m below the ground from x = 2.7 m towards the machine, holding cutting angle
# 0.3 rad, relaxed by eq. (7) where the bucket's joint limit forbids it. The machine is driven in
# joint angles, so the set points are joint angles and the limits are the URDF's velocities.
# `exmo plan ... --format ros` also writes the trajectory as a trajectory_msgs/JointTrajectory
# in the URDF's joint positions.
machine: excavator.yaml
method: cpc
sample_time: 10 ms
path: {type: line, from: [2.7, -1.25], to: [1.5, -1.25]}
speed: 0.15
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0.0, 1.2]
close_cycle: true
