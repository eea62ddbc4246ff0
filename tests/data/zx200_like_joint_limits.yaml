# MoveIt's joint_limits.yaml as a MoveIt Setup Assistant writes it: the arm's acceleration limit
# is switched off (its max_acceleration is then not a limit).
default_velocity_scaling_factor: 1.0
default_acceleration_scaling_factor: 1.0
joint_limits:
  arm_joint:
    has_velocity_limits: true
    max_velocity: 1.1
    has_acceleration_limits: false
    max_acceleration: 2.9
  boom_joint:
    has_velocity_limits: true
    max_velocity: 0.45
    has_acceleration_limits: true
    max_acceleration: 0.7
  bucket_end_joint:
    has_velocity_limits: true
    max_velocity: 0.5
    has_acceleration_limits: false
    max_acceleration: 0
  bucket_joint:
    has_velocity_limits: true
    max_velocity: 1.1
    has_acceleration_limits: true
    max_acceleration: 4.2
  swing_joint:
    has_velocity_limits: true
    max_velocity: 1.1
    has_acceleration_limits: true
    max_acceleration: 0.35
