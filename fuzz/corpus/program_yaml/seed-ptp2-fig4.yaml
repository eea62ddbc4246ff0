# The paper's Fig. 4: the path of ptp2-fig3.yaml completed by 4 more nodal points on the
# straight line (every 0.2 m). The tool's path is closer to the line as nodes are added. Timed
# the paper's way: PTP2's online law, each period's advance limited by the pump output.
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
