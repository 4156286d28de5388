# Dessert spoon as a flat plate: a 56 x 40 mm bowl on a 155 mm handle. About 190 mm long.
name: spoon
description: stainless dessert spoon
thickness_m: 0.0025
density_kg_m3: 7000          # stainless steel, thinned handle averaged
color_rgba: [0.62, 0.63, 0.66, 1.0]
parts:
  - {kind: ellipse, center_m: [0.062, 0.0], radii_m: [0.028, 0.020]}
  - {kind: taper, start_m: [-0.120, 0.0], end_m: [0.040, 0.0], start_width_m: 0.016, end_width_m: 0.008, round_ends: true}
