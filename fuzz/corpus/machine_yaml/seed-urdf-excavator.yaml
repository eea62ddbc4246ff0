# A machine driven in joint angles (docs/urdf.md): no cylinders, so no pump limit.
name: exmo_excavator
source: "imported from excavator.urdf by exmo machine import-urdf: joints boom_joint, arm_joint, bucket_joint and tip link bucket_tip, in the x-z plane of link cab"
ground_y: -1.05
boom: {length: 2.049780476051033}
arm: {length: 1.0501904589168578}
bucket: {length: 0.5660388679233962, teeth_angle: 0}
joints:
  boom: {min: -0.4737357876589571, max: 1.0922642123410429, max_speed: 0.45, max_acceleration: 0.8,
    urdf_joint: boom_joint, urdf_sign: -1, urdf_offset: 0.5970642123410429}
  arm: {min: -2.5848239706708505, max: -0.5103239706708507, max_speed: 0.6, max_acceleration: 1,
    urdf_joint: arm_joint, urdf_sign: 1, urdf_offset: -1.4374239706708507}
  bucket: {min: -2.865946903423961, max: 0.7838530965760389, max_speed: 0.9, max_acceleration: 1.5,
    urdf_joint: bucket_joint, urdf_sign: 1, urdf_offset: 2.423353096576039}
