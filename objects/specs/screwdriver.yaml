# Slotted screwdriver seen from above: a 28 mm handle and a 6 mm shaft, as a flat plate. 205 mm long.
name: screwdriver
description: slotted screwdriver, handle and shaft as a flat silhouette
thickness_m: 0.012
density_kg_m3: 1500          # plastic handle and steel shaft, averaged over the plate
color_rgba: [0.90, 0.62, 0.05, 1.0]
parts:
  - {kind: taper, start_m: [-0.100, 0.0], end_m: [-0.005, 0.0], start_width_m: 0.026, end_width_m: 0.028, round_ends: true}
  - {kind: taper, start_m: [-0.010, 0.0], end_m: [0.005, 0.0], start_width_m: 0.024, end_width_m: 0.012}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [0.095, 0.0], start_width_m: 0.006, end_width_m: 0.006}
  - {kind: taper, start_m: [0.095, 0.0], end_m: [0.105, 0.0], start_width_m: 0.006, end_width_m: 0.0045}
