# Default configuration of the pick-and-place pipeline.
# Units: metres, seconds; angles in degrees (keys *_deg); percentages in percent (keys *_pct).

detector:
  # The paper's step 1 and Table 1 ("Initialization of variables").
  work_size: 220      # step 2: the image is resized to 220 x 220 work pixels
  threshold: 0.9      # step 3: gray level (0-1) above which a pixel is white background (binarization: fixed)
  binarization: fixed # step 3: fixed (the paper) | otsu (Otsu's threshold) | border (background from the image edge)
  border_px: 3        # otsu/border: rows and columns of the image edge that show the background (input px)
  border_k: 4.0       # border: object when |gray - edge median| > max(border_floor, border_k * edge spread (MAD))
  border_floor: 0.1   # border: smallest gray difference from the background that is object (0.1: like 0.9 on white)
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
  inclination: ellipse   # step 10 as the paper: the equal-moment ellipse; "edges": the section's two edges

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
  check_settle_s: 1.0          # dropped from check_drop_m, the object must settle within this time
  check_drop_m: 0.005
  check_drift_max_m: 0.002     # ... moving at most this far sideways
  check_bounce_max_m: 0.001    # ... and never rising this far above its resting height
  check_rest_speed_max_m_s: 0.005
  check_mass_range_kg: [0.002, 2.0]

motion:
  # ruckig planning of the pick-and-place cycle; joint limits from robots/panda.yaml x speed_factor.
  speed_factor: 1.0            # the robot's limits as published (x f velocity, x f^2 acceleration, x f^3 jerk)
  cartesian_speed_m_s: 0.4     # straight TCP lines (descend, lift, place, retreat)
  cartesian_accel_m_s2: 1.6    # within the scaled joint limits without re-planning
  cartesian_jerk_m_s3: 20.0
  yaw_speed_deg_s: 90
  yaw_accel_deg_s2: 360
  yaw_jerk_deg_s3: 3600
  pregrasp_height_m: 0.06      # TCP starts its straight descent this far above the grasp
  lift_height_m: 0.10          # lowest object point ends >= 5 cm up (task.lift_min_m)
  retreat_height_m: 0.06
  settle_s: 0.25               # object settles on the table before the capture
  close_s: 0.3                 # 25 mm per finger at 0.1 m/s, then the force builds
  hold_s: 1.0                  # hold after lifting, then the grasp check
  release_s: 0.25
  release_above_m: 0.004
  path_ik_max_error_m: 1.0e-4    # a path sample whose IK misses by more is out of reach ...
  path_ik_max_error_deg: 0.0573  # ... or by more than this (1e-3 rad)

task:
  place_xy_m: [0.45, -0.33]    # where the object's centroid should end up (a marked spot)
  place_marker_size_m: 0.06
  lift_min_m: 0.05             # grasp success: lowest point >= 5 cm above the table after the hold
  place_tolerance_m: 0.03      # place success: at rest within 3 cm of the target
  rest_speed_m_s: 0.01
  rest_wait_s: 1.0

scene:
  # The simulated cell (world frame: z up, origin at the robot base).
  physics_hz: 240               # fixed time step 1/240 s; simulated time = steps / physics_hz
  solver_iterations: 150
  gravity_mps2: 9.81
  table_size_m: [1.2, 1.0, 0.05]
  table_center_xy_m: [0.45, 0.0]
  table_height_m: 0.0           # z of the table top
  table_rgba: [1.0, 1.0, 1.0, 1.0]   # uniform white, no texture: the detector's 0.9 threshold; each in [0, 1]
  table_texture: none           # none (uniform table_rgba) | wood | checker | noise (printed speckle), tinted by table_rgba
  table_texture_scale_m: 0.04   # one period of the print on the table: checker square, ring spacing, speckle size
  table_texture_seed: 0         # the print's own seed (phase, grain, speckle); the run's --seed is not used
  table_lateral_friction: 0.8
  light_direction: [0.0, 0.0, 1.0]   # towards the light, world frame; any non-zero vector
  light_ambient: 0.6            # TinyRenderer: ambient + diffuse = 1 keeps the lit table pure white
  light_diffuse: 0.4
  light_specular: 0.0
  shadows: false                # shadows put dark pixels on the white table
  camera:                       # the camera as mounted: the simulator's ground truth
    width: 640
    height: 640
    fov_deg: 30                 # vertical; 0.45 m of table seen from 0.84 m
    near_m: 0.1
    far_m: 3.0
    supersample: 1              # samples per pixel side (calibrate renders with calibration.supersample)
    position_m: [0.5, 0.0, 0.84]
    rpy_deg: [180.0, 0.0, -90.0]   # top-down; image up = world +x, image right = world -y

camera:
  # The camera model the pipeline trusts (K, T_world_cam). null = as mounted (scene.camera);
  # set a value to rehearse a wrong calibration (pickdemo calibrate must then fail).
  fov_deg: null
  position_m: null
  rpy_deg: null

robot:
  description: robots/panda.yaml
  ik_tolerance_m: 1.0e-6        # Pinocchio IK (pipeline/robot/kinematics.py), path samples and endpoints alike
  ik_tolerance_deg: 1.0e-4
  ik_max_iterations: 100        # damped-least-squares steps per start
  ik_restarts: 16               # pre-grasp / place endpoints: cold restarts from home and the seed
  settle_steps: 480
  detector_box: derived         # detector A/B from gripper geometry + camera scale; "config" uses detector.A/B
  min_section_m: 0.004          # derived box: Pmin = this / (opening + 2 tips); Table 1's 20 % would mean 16 mm
  grasp_openings_m: [0.05, 0.08]   # jaws approach 50 mm open (A = 50 mm + 2 tips); no grip zone: 80 mm (the Panda's max)
  inclination: edges            # derived box: step 10 from the section's two edges (sections thicker than B)
  box_stride_m: 0.01            # derived box: the cuts move 1 cm (5 work px here) between positions
  finer_retries: 2              # no grip zone: search again with half the stride (5 -> 2 -> 1 px), at most twice

locate:
  pad_centre_fraction: 0.5      # the pads' centre at half the object's height under the grasp ...
  min_grip_depth_m: 0.002       # ... their ends at least 2 mm below its top ...
  hand_clearance_m: 0.006       # ... the hand at least 6 mm above its top ...
  table_clearance_m: 0.0        # ... and the pad ends not below the table top (thin plates need them there)
  depth_window_px: 3            # gray source: half window (camera px) searched for the nearest surface
  height_sample_m: 0.002        # spacing of the height samples between the jaws

grasp_choice:
  # Which candidate the cell grasps (pipeline/task/grasp_choice.py). Costs in work pixels of lever.
  rule: robot                   # "paper": steps 15-17
  closing_weight: 0.2
  contact_weight: 1.0
  clearance_weight: 0.5
  clearance_cap_m: 0.005
  min_clearance_m: 0.004        # less free gap beside the section: the next (wider) approach opening is tried first
  inc_weight_m_per_deg: 0.0005

perception:
  # RGB-D frame -> object mask (pipeline/perception/segmentation.py): the detector's steps 4-19 run on it.
  source: depth                 # height above the table plane (+ colour); "gray": the paper's step 3 on the image
  min_height_m: 0.0015          # thinnest object part 2.5 mm
  close_px: 1
  colour: true                  # flat parts: colour far from the table's colour model, shadows excluded
  colour_min_distance: 0.15
  colour_spread_k: 6.0
  colour_max_table_spread: 0.05
  shadow_min_scale: 0.2
  shadow_ratio_tolerance: 0.08
  colour_open_px: 1

calibration:
  supersample: 3                # 3 x 3 samples per pixel: anti-aliased edges, sub-pixel corners (~1 s a render)
  board_squares: [9, 7]
  board_square_m: 0.03
  board_thickness_m: 0.004
  board_texture_px_per_square: 64
  n_poses: 8                    # one flat on the table (extrinsics reference) + 7 tilted
  max_tilt_deg: 35
  max_offset_m: 0.06
  lift_m: 0.02                  # lowest edge of a tilted board above the table
  corner_window_px: 12
  markers_grid: [5, 5]
  marker_size_m: 0.012
  marker_height_m: 0.0002        # printed markers: their sides would pull the centroid inwards
  marker_fov_fraction: 0.8
  touch_clearance_m: 0.002
  seed: 0
  max_reprojection_rms_px: 0.1
  max_intrinsics_rel_error: 0.005
  max_extrinsic_translation_mm: 2.0
  max_extrinsic_rotation_deg: 0.2
  max_deprojection_mean_px: 0.5
  max_touch_mm: 2.0

video:
  # pickdemo run --video: a side camera, rendered headless with TinyRenderer
  fps: 20
  width: 480
  height: 360
  fov_deg: 45
  eye_m: [1.2, -1.2, 1.0]
  target_m: [0.4, -0.1, 0.25]
