# 13 mm combination spanner: open end (jaw angled 15 deg) at +x, ring end at -x. About 176 mm long.
name: wrench
description: 13 mm combination spanner, open end and ring end
thickness_m: 0.006
density_kg_m3: 7850          # chrome-vanadium steel
color_rgba: [0.45, 0.47, 0.50, 1.0]
parts:
  - {kind: taper, start_m: [-0.066, 0.0], end_m: [0.066, 0.0], start_width_m: 0.014, end_width_m: 0.016}
  - {kind: disc, center_m: [0.074, 0.0], radius_m: 0.0165}
  - {kind: ring, center_m: [-0.074, 0.0], radii_m: [0.0145, 0.0145], wall_m: 0.0065}
  - {kind: taper, op: cut, start_m: [0.070, -0.0011], end_m: [0.100, 0.0070], start_width_m: 0.013, end_width_m: 0.013}
