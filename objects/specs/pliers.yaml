# Combination pliers, closed (the paper's "pliers (clamp)"). Pivot at the origin, jaws towards +x,
# handles diverging towards -x. About 195 mm long; a pipe-grip hole behind the jaw tips.
name: pliers
description: combination pliers, jaws closed, handles splayed
thickness_m: 0.010
density_kg_m3: 5500          # steel with plastic-dipped handles, averaged
color_rgba: [0.75, 0.10, 0.10, 1.0]
parts:
  - {kind: polygon, points_m: [[0.0, 0.011], [0.045, 0.005], [0.048, 0.0], [0.045, -0.005], [0.0, -0.011]]}
  - {kind: disc, center_m: [0.0, 0.0], radius_m: 0.012}
  - {kind: taper, start_m: [-0.005, 0.006], end_m: [-0.135, 0.024], start_width_m: 0.013, end_width_m: 0.017, round_ends: true}
  - {kind: taper, start_m: [-0.005, -0.006], end_m: [-0.135, -0.024], start_width_m: 0.013, end_width_m: 0.017, round_ends: true}
  - {kind: ellipse, op: cut, center_m: [0.020, 0.0], radii_m: [0.006, 0.003]}
