# The paper's Fig. 7 cut (examples/cpc-fig7.yaml) under the site's fences (fences/site.yaml):
# the teeth cut 43 mm above the floor fence and stop 0.5 m short of the cab wall. The summary
# gives each fence's closest approach; a cut programmed deeper is refused, naming the fence.
machine: exact
method: cpc
sample_time: 10 ms
path: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}
speed: 0.15
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0.0, 1.2]
close_cycle: true
fences: fences/site.yaml
