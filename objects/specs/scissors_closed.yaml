# Office scissors, closed (the paper's "closed scissors"). Pivot at the origin. About 167 mm long.
name: scissors_closed
description: office scissors, blades closed, two finger rings side by side
thickness_m: 0.006
density_kg_m3: 4500          # steel blades and plastic handles, averaged
color_rgba: [0.10, 0.30, 0.75, 1.0]
parts:
  - {kind: taper, start_m: [0.0, 0.0], end_m: [0.090, 0.0], start_width_m: 0.016, end_width_m: 0.003}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [0.088, -0.002], start_width_m: 0.014, end_width_m: 0.002}
  - {kind: disc, center_m: [0.0, 0.0], radius_m: 0.007}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [-0.0440, 0.01345], start_width_m: 0.011, end_width_m: 0.008}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [-0.0440, -0.01345], start_width_m: 0.011, end_width_m: 0.008}
  - {kind: ring, center_m: [-0.0612, 0.0187], radii_m: [0.018, 0.014], wall_m: 0.0035, angle_deg: -17}
  - {kind: ring, center_m: [-0.0612, -0.0187], radii_m: [0.018, 0.014], wall_m: 0.0035, angle_deg: 17}
