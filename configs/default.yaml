# Default configuration of the pick-and-place pipeline.
# Units: metres, seconds; angles in degrees (keys *_deg); percentages in percent (keys *_pct).

detector:
  # The paper's step 1 and Table 1 ("Initialization of variables").
  work_size: 220      # step 2: the image is resized to 220 x 220 work pixels
  threshold: 0.9      # step 3: gray level (0-1) above which a pixel is white background
  A: 50               # box rows along the closing axis: opening + tip thickness (work px)
  B: 30               # box columns: finger width (work px); A=50, B=30 as in Tables 2-3
  stride: 10          # box displacement between cuts (work px)
  grade_deg: 5        # rotation step of the image (Table 1: Grade)
  inc_max_deg: 15     # largest section inclination (Table 1: Inc max)
  pmax_pct: 90        # Eq. 3 (Table 1: Pmax)
  pmin_pct: 20        # Eq. 4 (Table 1: Pmin)
  pg_pct: 10          # Eq. 6: share of A taken by each tip (Table 1: Pg)
  wh_pct: 98          # Eq. 8: noise factor (Table 1: wh)
  top_k_area: 10      # step 15: the 10 largest cuts compete on |inc|

objects:
  # What is picked, where it lies, and the thresholds of `pickdemo objects check`.
  name: scissors_open          # a registered name (pickdemo objects list) or a .urdf / .obj / .stl path
  mesh_scale: 1.0              # metres per unit of a user OBJ/STL (0.001 for a mesh in millimetres)
  mesh_density_kg_m3: 1000     # a user mesh becomes a uniform solid of this density
  mesh_lateral_friction: 0.8
  # pose: {x_m: 0.5, y_m: 0.0, yaw_deg: 30}   # fixed centroid pose; absent: random (seeded)
  reach_min_m: 0.30            # object centre at least this far from the robot base (horizontal)
  reach_max_m: 0.75            # ... and at most this far
  view_margin_m: 0.01          # the whole object stays this far inside the camera's view
  placement_tries: 2000
  check_iou_min: 0.95          # rendered top-down mask vs the spec's profile
  check_settle_s: 1.0          # dropped from rest, the object must settle within this time
  check_drift_max_m: 0.002     # ... moving at most this far sideways
  check_bounce_max_m: 0.001    # ... and never rising this far above its resting height
  check_rest_speed_max_m_s: 0.005
  check_mass_range_kg: [0.002, 2.0]
