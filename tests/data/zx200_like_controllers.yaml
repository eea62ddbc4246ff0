# A ros2_control parameter file as MoveIt configurations write it: the controllers under the
# wildcard namespace, the trajectory controller driving five joints.
/**:
  controller_manager:
    ros__parameters:
      update_rate: 100
      upper_arm_controller:
        type: joint_trajectory_controller/JointTrajectoryController
      joint_state_broadcaster:
        type: joint_state_broadcaster/JointStateBroadcaster
  upper_arm_controller:
    ros__parameters:
      joints:
        - swing_joint
        - boom_joint
        - arm_joint
        - bucket_joint
        - bucket_end_joint
      command_interfaces:
        - effort
      state_interfaces:
        - position
        - velocity
  bucket_only_controller:
    ros__parameters:
      joints: [bucket_joint]
