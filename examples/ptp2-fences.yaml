# The paper's Fig. 4 (ptp2-fig4.yaml) under fences (docs/fences.md): a ceiling over the boom, a
# front wall beyond the bucket, and a buried pipe as a zone under the cut. The plan crosses none;
# summary.json gives each one's closest approach, and the report draws them.
machine: exact
sample_time: 10 ms
method: ptp2
space: cylinders
points:
  - [1.089781, 1.194685, 1.052883]   # tip (2.6, -1.1), phi -1.60
  - [1.097086, 1.234809, 1.060871]   # tip (2.4, -1.1), phi -1.76
  - [1.100724, 1.271997, 1.068652]   # tip (2.2, -1.1), phi -1.92
  - [1.100837, 1.306929, 1.075531]   # tip (2.0, -1.1), phi -2.08
  - [1.097309, 1.340008, 1.081019]   # tip (1.8, -1.1), phi -2.24
  - [1.089811, 1.371385, 1.084743]   # tip (1.6, -1.1), phi -2.40
interpolation: linear
timing: {mode: pump}
limits: {pump_flow: "30 l/min"}
fences:
  - {type: ceiling, y: "0.8 m"}
  - {type: front_wall, x: "3.0 m"}
  - {type: zone, polygon: [[1.9, -1.5], [2.3, -1.5], [2.3, -1.3], [1.9, -1.3]]}
