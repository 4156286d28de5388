# Office scissors, open about 30 degrees (the paper's "open scissors"). Pivot at the origin,
# blades towards +x, finger rings towards -x. About 161 mm long, rings 29 x 21 mm inside.
name: scissors_open
description: office scissors, blades open 30 deg, two finger rings
thickness_m: 0.006
density_kg_m3: 4500          # steel blades and plastic handles, averaged
color_rgba: [0.80, 0.25, 0.10, 1.0]
parts:
  - {kind: taper, start_m: [0.0, 0.0], end_m: [0.0850, 0.0228], start_width_m: 0.014, end_width_m: 0.002}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [0.0850, -0.0228], start_width_m: 0.014, end_width_m: 0.002}
  - {kind: disc, center_m: [0.0, 0.0], radius_m: 0.007}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [-0.0417, 0.0194], start_width_m: 0.011, end_width_m: 0.008}
  - {kind: taper, start_m: [0.0, 0.0], end_m: [-0.0417, -0.0194], start_width_m: 0.011, end_width_m: 0.008}
  - {kind: ring, center_m: [-0.0580, 0.0270], radii_m: [0.018, 0.014], wall_m: 0.0035, angle_deg: -25}
  - {kind: ring, center_m: [-0.0580, -0.0270], radii_m: [0.018, 0.014], wall_m: 0.0035, angle_deg: 25}
