# PTP2 on the URDF-imported excavator: three nodal points in joint angles (exmo's θ, not the
# URDF's q; `exmo fk --machine examples/urdf/excavator.yaml --joints b,a,k` shows the tip),
# cubic interpolation, timed time-optimally under the URDF's velocity limits and the imported
# acceleration limits.
machine: excavator.yaml
method: ptp2
space: joints
points:
  - [0.6, -1.6, -1.2]
  - [0.2, -1.2, -1.8]
  - [-0.1, -0.9, -2.4]
interpolation: cubic
timing: {mode: time_optimal}
