# Curved surgical (Metzenbaum-type) scissors, closed (the paper's "curved scissors").
# Pivot at the origin; the blades curve towards +y along a 100 mm radius. About 140 mm long,
# rings 28 x 22 mm inside (a Panda finger pad, 17.5 x 15.2 mm, passes through).
name: scissors_curved
description: surgical scissors with curved blades, closed, two finger rings
thickness_m: 0.005
density_kg_m3: 7900          # stainless steel
color_rgba: [0.55, 0.57, 0.60, 1.0]
parts:
  - {kind: arc, center_m: [0.0, 0.100], radius_m: 0.100, start_deg: -90, end_deg: -62, start_width_m: 0.010, end_width_m: 0.002}
  - {kind: disc, center_m: [0.0, 0.0], radius_m: 0.0055}
  - {kind: taper, start_m: [0.0, 0.001], end_m: [-0.062, 0.012], start_width_m: 0.006, end_width_m: 0.0045}
  - {kind: taper, start_m: [0.0, -0.001], end_m: [-0.062, -0.012], start_width_m: 0.006, end_width_m: 0.0045}
  - {kind: ring, center_m: [-0.076, 0.0155], radii_m: [0.0165, 0.0135], wall_m: 0.0025}
  - {kind: ring, center_m: [-0.076, -0.0155], radii_m: [0.0165, 0.0135], wall_m: 0.0025}
