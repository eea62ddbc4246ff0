# Site fences for the `exact` arm (docs/fences.md): a floor that no guarded part may go below
# (a buried pipe's cover), and a cab wall that keeps the bucket off the machine's own cab. Any
# program can take them, as `fences: fences/site.yaml` from examples/.
fences:
  - {type: floor, y: "-1.20 m"}
  - {type: cab_wall, x: "1.0 m"}
fence_margin: "5 cm"
