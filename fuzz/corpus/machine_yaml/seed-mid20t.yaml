# exmo machine preset: generic 20-tonne-class backhoe excavator fixture.
# Machine frame: origin at the boom foot pin, x forward, y up (metres, radians).
# Boom 5.7 m (foot pin -> arm pin chord), arm 2.9 m, bucket tip radius 1.5 m.
# All pin positions are ESTIMATES chosen to give typical 20 t working ranges:
#   boom -45..+55 deg, arm -40..-160 deg (rel. to boom), bucket +35..-135 deg (rel. to arm),
#   max reach ~9.6 m from the boom foot, cylinders max_length <= 1.6 * min_length.
name: generic 20 t excavator
source: estimated geometry for a generic 20 t class excavator, designed to give typical working ranges; not a published machine
ground_y: -1.9
base:   {boom_cylinder_base: [0.308, -0.846]}
boom:   {length: 5.700, boom_cylinder_rod: [2.668, 0.850], arm_cylinder_base: [3.392, 1.586]}
arm:    {length: 2.900, arm_cylinder_rod: [-0.678, 0.425], bucket_cylinder_base: [0.054, 0.588],
         rocker_pivot: [2.442, -0.063]}
bucket: {length: 1.500, link_pin: [-0.023, 0.384], teeth_angle: 0.0}
linkage: {rocker_length: 0.749, link_length: 0.739}
assembly: {boom: ccw, arm: cw, rocker: cw, link: cw}
# Bores, rods and counts are typical estimates for a 20 t machine, not data of a real one.
cylinders:
  boom:   {min_length: 2.230, max_length: 3.560, bore: 0.135, rod: 0.095, count: 2}
  arm:    {min_length: 2.220, max_length: 3.550, bore: 0.140, rod: 0.100, count: 1}
  bucket: {min_length: 1.897, max_length: 2.933, bore: 0.120, rod: 0.085, count: 1}
# Hydraulics are typical estimates: two ~220 l/min pumps (about 400 l/min usable),
# cylinder speeds in m/s, accelerations in m/s^2.
hydraulics: {pump_flow: "400 l/min", max_speed: {boom: 0.30, arm: 0.35, bucket: 0.40},
             max_acceleration: {boom: 1.0, arm: 1.5, bucket: 2.0}, max_pressure: "343 bar"}
masses: {boom: 1900, arm: 950, bucket: 850}  # kg, typical estimates, for the gravity load
