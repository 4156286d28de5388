# Surgical scalpel: a No. 3 handle with a No. 10 blade (the paper's "scalpel"). About 172 mm long.
name: scalpel
description: surgical scalpel, flat handle and curved-belly blade
thickness_m: 0.003
density_kg_m3: 6000          # steel handle with its grip recess, averaged
color_rgba: [0.50, 0.52, 0.55, 1.0]
parts:
  - {kind: taper, start_m: [-0.125, 0.0], end_m: [0.0, 0.0], start_width_m: 0.0095, end_width_m: 0.008, round_ends: true}
  - {kind: polygon, points_m: [[-0.002, -0.0035], [0.022, -0.005], [0.034, -0.0035], [0.041, 0.0], [0.038, 0.0035], [-0.002, 0.0035]]}
