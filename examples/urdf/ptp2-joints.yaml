# PTP2 on the URDF-imported excavator: three nodal points in the URDF's joint positions (as
# /joint_states shows them; `exmo fk --machine examples/urdf/excavator.yaml --joints b,a,k` shows
# the tip), cubic interpolation, timed time-optimally under the URDF's velocity limits and the
# imported acceleration limits.
machine: excavator.yaml
method: ptp2
space: joints
points:
  - [0.0, -0.16, -3.62]
  - [0.4, 0.24, -4.22]
  - [0.7, 0.54, -4.82]
interpolation: cubic
timing: {mode: time_optimal}
