# The eXact excavator arm: the default machine.
# Geometry (every pin, length and stroke) is the published geometry of the eXact arm, as used
# by the eXactMPC model. The bores, rods and all of `hydraulics` are NOT published: they are
# assumptions for a machine of this size (a 63/35 mm boom and arm cylinder, a 50/30 mm bucket
# cylinder, a 40 l/min pump), chosen so that pump-flow limits bite in realistic motions.
name: eXact arm
source: published geometry of the eXact excavator arm (eXactMPC); bores, rods and hydraulics are assumptions for a machine of its size
ground_y: -0.95737
base:   {boom_cylinder_base: [0.135, -0.264]}
boom:   {length: 2.050, boom_cylinder_rod: [1.025, 0.278], arm_cylinder_base: [0.977, 0.737]}
arm:    {length: 1.050, arm_cylinder_rod: [-0.251, 0.158], bucket_cylinder_base: [-0.134, 0.320],
         rocker_pivot: [0.880, 0.0]}
bucket: {length: 0.567, link_pin: [-0.014, 0.164], teeth_angle: 0.0}
linkage: {rocker_length: 0.240, link_length: 0.240}
assembly: {boom: ccw, arm: cw, rocker: cw, link: cw}
cylinders:
  boom:   {min_length: 0.905, max_length: 1.305, bore: 0.063, rod: 0.035, count: 1}  # bore, rod assumed
  arm:    {min_length: 1.046, max_length: 1.556, bore: 0.063, rod: 0.035, count: 1}  # bore, rod assumed
  bucket: {min_length: 0.840, max_length: 1.260, bore: 0.050, rod: 0.030, count: 1}  # bore, rod assumed
hydraulics:  # assumed, not published
  pump_flow: "40 l/min"
  max_speed: {boom: 0.25, arm: 0.30, bucket: 0.35}
  max_acceleration: {boom: 1.0, arm: 1.2, bucket: 1.5}
  max_pressure: "200 bar"
masses: {boom: 150, arm: 70, bucket: 50}  # kg, assumed, for the simulation's gravity load
