# Straight tweezers lying on edge: two spring arms in a V, tips 12 mm apart. About 120 mm long.
name: tweezers
description: stainless tweezers, arms open in a V
thickness_m: 0.004
density_kg_m3: 7900          # stainless steel
color_rgba: [0.60, 0.62, 0.65, 1.0]
parts:
  - {kind: taper, start_m: [-0.005, 0.0], end_m: [0.012, 0.0], start_width_m: 0.012, end_width_m: 0.012, round_ends: true}
  - {kind: taper, start_m: [0.0, 0.0035], end_m: [0.115, 0.0075], start_width_m: 0.006, end_width_m: 0.002}
  - {kind: taper, start_m: [0.0, -0.0035], end_m: [0.115, -0.0075], start_width_m: 0.006, end_width_m: 0.002}
