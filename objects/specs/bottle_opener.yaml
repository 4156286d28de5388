# Flat bottle opener: a 100 x 35 mm plate with the cap opening and a key-ring hole.
name: bottle_opener
description: flat steel bottle opener with a key-ring hole
thickness_m: 0.003
density_kg_m3: 7850          # steel
color_rgba: [0.20, 0.50, 0.30, 1.0]
parts:
  - {kind: taper, start_m: [-0.0325, 0.0], end_m: [0.0325, 0.0], start_width_m: 0.035, end_width_m: 0.035, round_ends: true}
  - {kind: polygon, op: cut, points_m: [[0.018, -0.010], [0.040, -0.010], [0.040, 0.004], [0.032, 0.011], [0.018, 0.011]]}
  - {kind: disc, op: cut, center_m: [-0.036, 0.0], radius_m: 0.004}
