# Pin-tumbler door key: a round bow with a key-ring hole and a toothed blade. About 58 mm long.
name: key
description: brass door key with a key-ring hole
thickness_m: 0.0025
density_kg_m3: 8500          # brass
color_rgba: [0.72, 0.58, 0.25, 1.0]
parts:
  - {kind: disc, center_m: [-0.012, 0.0], radius_m: 0.013}
  - {kind: polygon, points_m: [[-0.002, -0.004], [0.040, -0.004], [0.045, 0.0], [0.045, 0.002], [0.041, 0.005], [0.037, 0.002], [0.033, 0.005], [0.029, 0.002], [0.025, 0.005], [0.021, 0.002], [0.017, 0.005], [0.013, 0.002], [0.009, 0.005], [-0.002, 0.005]]}
  - {kind: disc, op: cut, center_m: [-0.018, 0.0], radius_m: 0.0035}
