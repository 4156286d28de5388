# 5 mm hex (Allen) key: a 90 mm long arm and a 30 mm short arm.
name: hex_key
description: 5 mm hex key, L-shaped
thickness_m: 0.005
density_kg_m3: 7850          # steel
color_rgba: [0.12, 0.12, 0.14, 1.0]
parts:
  - {kind: polygon, points_m: [[0.0, 0.0], [0.090, 0.0], [0.090, 0.005], [0.005, 0.005], [0.005, 0.030], [0.0, 0.030]]}
