# Flat L corner bracket: two 60 x 20 mm arms, two 5 mm screw holes in each.
name: l_bracket
description: galvanised steel flat corner bracket with four screw holes
thickness_m: 0.003
density_kg_m3: 7850          # steel
color_rgba: [0.35, 0.40, 0.45, 1.0]
parts:
  - {kind: polygon, points_m: [[0.0, 0.0], [0.060, 0.0], [0.060, 0.020], [0.020, 0.020], [0.020, 0.060], [0.0, 0.060]]}
  - {kind: disc, op: cut, center_m: [0.030, 0.010], radius_m: 0.0025}
  - {kind: disc, op: cut, center_m: [0.050, 0.010], radius_m: 0.0025}
  - {kind: disc, op: cut, center_m: [0.010, 0.030], radius_m: 0.0025}
  - {kind: disc, op: cut, center_m: [0.010, 0.050], radius_m: 0.0025}
