# Slotted kitchen turner: a 90 x 75 mm blade with three slots on a 140 mm handle. About 255 mm long.
name: spatula
description: slotted nylon kitchen turner
thickness_m: 0.005
density_kg_m3: 1200          # nylon
color_rgba: [0.15, 0.15, 0.15, 1.0]
parts:
  - {kind: polygon, points_m: [[0.0, -0.024], [0.090, -0.0375], [0.095, 0.0], [0.090, 0.0375], [0.0, 0.024]]}
  - {kind: taper, start_m: [-0.025, 0.0], end_m: [0.002, 0.0], start_width_m: 0.016, end_width_m: 0.036}
  - {kind: taper, start_m: [-0.160, 0.0], end_m: [-0.020, 0.0], start_width_m: 0.026, end_width_m: 0.018, round_ends: true}
  - {kind: taper, op: cut, start_m: [0.020, -0.015], end_m: [0.075, -0.020], start_width_m: 0.006, end_width_m: 0.006, round_ends: true}
  - {kind: taper, op: cut, start_m: [0.020, 0.0], end_m: [0.078, 0.0], start_width_m: 0.006, end_width_m: 0.006, round_ends: true}
  - {kind: taper, op: cut, start_m: [0.020, 0.015], end_m: [0.075, 0.020], start_width_m: 0.006, end_width_m: 0.006, round_ends: true}
