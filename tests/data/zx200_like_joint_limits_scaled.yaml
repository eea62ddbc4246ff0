# Every fixture joint with an acceleration limit, scaled by the default factors as MoveIt does.
default_velocity_scaling_factor: 0.5
default_acceleration_scaling_factor: 0.25
joint_limits:
  boom_joint: {has_velocity_limits: true, max_velocity: 0.45, has_acceleration_limits: true, max_acceleration: 0.8}
  arm_joint: {has_velocity_limits: true, max_velocity: 1.1, has_acceleration_limits: true, max_acceleration: 2.0}
  bucket_joint: {has_velocity_limits: false, has_acceleration_limits: true, max_acceleration: 4.0,
                 has_position_limits: true, min_position: -0.5, max_position: 2.0}
