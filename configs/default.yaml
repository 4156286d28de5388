# Configuration of the pick-and-place pipeline: the one source of every default.
# pipeline/settings.py gives each key its type and range; a key missing here is an error. A user
# --config FILE is merged over this file key by key, so it needs only the keys it changes.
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
  # An image file given to detect is checked before OpenCV decodes it: a regular file within a size,
  # its header's width x height within a pixel count (a 1.6 MB PNG can declare 40,000 x 40,000 px).
  image_max_pixels: 50000000   # 50 Mpx (a 48 Mpx phone photo passes); decoded as float gray: 200 MB
  image_max_mb: 100            # the file itself, MB

objects:
  # What is picked, where it lies, and the thresholds of `pickdemo objects check`.
  name: scissors_open          # a registered name (pickdemo objects list) or a .urdf / .obj / .stl path
  mesh_scale: 1.0              # metres per unit of a user OBJ/STL (0.001 for a mesh in millimetres)
  mesh_density_kg_m3: 1000     # a user mesh becomes a uniform solid of this density
  mesh_lateral_friction: 0.8   # lateral friction of a user mesh
  # A round object lying on a table stops rolling; in Bullet, with no rolling friction on either
  # side, a user's <cylinder> (a faceted hull) rocking on the table even gains speed (a rod nudged
  # at 1 cm/s rolled 12 cm in 2 s). A user URDF with round collision shapes (cylinder, sphere,
  # capsule) and none of its own gets this one when loaded (the file is left as it is). Not given
  # to the table: on the table's side it keeps a resting plate's contacts busy for all 150 solver
  # iterations every step.
  round_rolling_friction: 0.001    # m; nudged at 5 cm/s, that rod then rolls 3.5 mm and stops
  round_spinning_friction: 0.001   # m
  # A user URDF's inertia (docs/objects.md, "Implausible physics"). Public collections carry
  # placeholders (1 kg m^2 about x and y, 0 about z, for a 0.1 kg blob 4 cm across): Bullet cannot
  # turn such a body about z, and it slips in the fingers when the tool turns. from_mesh loads a copy
  # whose inertial is its collision shape's as a uniform solid at the file's mass (centre of mass,
  # axes, moments), as PyBullet itself does (a box) unless told to use the file's; as_given keeps it.
  inertia: from_mesh
  check_gyration_ratio_max: 3.0        # a radius of gyration 3x off its shape's (either way) is implausible
  check_density_range_kg_m3: [10, 23000]   # mass / collision volume: foam to osmium
  check_friction_range: [0.1, 2.0]     # lateral friction outside this is implausible (or missing: 0.5)
  check_rolling_friction_max_m: 0.01   # rolling or spinning friction above this, m
  mesh_rgba: [0.3, 0.3, 0.35, 1.0]   # colour of a user mesh, each in [0, 1]
  mesh_vhacd_max_hulls: 32     # a non-convex user mesh is split by V-HACD into at most this many convex hulls ...
  mesh_vhacd_resolution: 100000   # ... at this voxel resolution
  # A user's files are checked before PyBullet, trimesh or shapely read them (docs/objects.md,
  # "Files the cell refuses"): regular files only, each within a size, every number finite.
  max_urdf_mb: 10              # a URDF larger than this is refused unread (the Panda's is 0.03 MB)
  max_mesh_mb: 256             # ... and a mesh (OBJ/STL, or one a URDF names): 2 million triangles are 100 MB
  max_length_m: 1000           # largest length in a URDF (origins, sizes) or mesh vertex after its scale, m
  max_value: 1.0e6             # largest magnitude of any other URDF number: mass, inertia, friction, limits
  pose: null                   # fixed centroid pose, e.g. {x_m: 0.5, y_m: 0.0, yaw_deg: 30}; null: random (seeded)
  reach_min_m: 0.30            # object centre at least this far from the robot base (horizontal)
  reach_max_m: 0.75            # ... and at most this far
  primitive_scale: 1.0         # generated primitives (primitive_<N>) scaled: lengths x this, mass x its cube (a small arm's jaw)
  primitive_height_max_m: null # ... and any still taller than this scaled down to it (a small arm's reach); null: no cap
  view_margin_m: 0.01          # the whole object stays this far inside the camera's view
  placement_tries: 2000        # random poses drawn before no fitting pose is reported
  spawn_gap_m: 0.0005          # an object is put this far above the table, then drops onto it
  check_iou_min: 0.95          # rendered top-down mask vs the spec's profile
  check_collision_iou_min: 0.98   # collision outline (core + PyBullet's margin) vs the profile
  check_settle_s: 1.0          # dropped from check_drop_m, the object must settle within this time
  check_drop_m: 0.005          # height above its resting height the object is dropped from
  check_drift_max_m: 0.002     # ... moving at most this far sideways
  check_bounce_max_m: 0.001    # ... and never rising this far above its resting height
  check_rest_speed_max_m_s: 0.005   # ... and counting as at rest below this speed
  check_max_tilt_deg: 1.0      # ... and lying flat: its z axis within this of the vertical
  check_mass_range_kg: [0.002, 2.0]   # plausible mass of a pickable object
  check_section_step_deg: 5.0  # grip check: closing directions tried every this many degrees ...
  check_section_stride_m: 0.002   # ... finger-wide strips every this many metres along each ...
  check_section_pad_fill: 0.9  # ... and a strip counts when the object fills this share of the pad width
  check_ray_clearance_m: 0.05  # hole rays start this far above the object and end this far below the table
  check_finger_box_height_m: 0.05   # height of the finger-pad box pushed through a hole (more than any plate)
  check_mask_view_fill: 0.85   # the mask check's camera is lowered until the object fills this share of the half image
  sheet_yaw_deg: 20            # objects sheet: every object lies at this yaw (not a multiple of Grade) ...
  sheet_settle_s: 0.25         # ... and settles this long before the capture

motion:
  # ruckig planning of the pick-and-place cycle; joint limits from robots/panda.yaml x speed_factor.
  speed_factor: 1.0            # the robot's limits as published (x f velocity, x f^2 acceleration, x f^3 jerk)
  cartesian_speed_m_s: 0.4     # straight TCP lines (descend, lift, place, retreat)
  cartesian_accel_m_s2: 1.6    # within the scaled joint limits without re-planning
  cartesian_jerk_m_s3: 20.0    # jerk limit of the straight lines
  yaw_speed_deg_s: 90          # yaw limits of the straight lines (the tool turns about the vertical)
  yaw_accel_deg_s2: 360
  yaw_jerk_deg_s3: 3600
  replan_speed_scale: 0.7      # a line over the joint limits is re-planned with its limits scaled by this (v x f, a x f^2, j x f^3) ...
  max_replans: 8               # ... at most this often, then it is infeasible
  pregrasp_height_m: 0.06      # TCP starts its straight descent this far above the grasp
  lift_height_m: 0.10          # lowest object point ends >= 5 cm up (task.lift_min_m)
  obstacle_clearance_m: 0.03   # among other objects: the pre-grasp's pad ends and the lifted object's bottom 3 cm above the tallest
  approach_drop_m: 0.1         # ... and the pre-grasp is reached straight down from 10 cm above it (the hand turns up there)
  retreat_height_m: 0.06       # straight retreat after the release
  settle_max_s: 2.0            # the dropped object rests (scene.sleep_*) before the capture, waiting at most this (a blob that topples off its spawn pose takes 1 s)
  close_max_s: 0.6             # the close ends once gripped (below), or after this (50 -> 3 mm takes about 0.4 s) ...
  grip_force_fraction: 0.95    # ... gripped: both fingers push with 95 % of robot grip_force_n ...
  grip_stall_m: 1.0e-4         # ... and the pad gap changed by less than 0.1 mm (coupled fingers centre the object; it may still turn into the jaws, squeezed on in the lift) ...
  grip_settle_steps: 3         # ... over the last 3 physics steps
  hold_s: 1.0                  # hold after lifting, then the grasp check (a turn at the lift is part of it)
  # The place turn is made right after the lift, where the object was (docs/placing.md, "Slip in
  # the hand"): an object that turns with the pads leaves their gap alone; one they rub round (a
  # file whose inertia about the vertical is zero or huge) pushes them apart or lets them close.
  turn_at_lift: true
  turn_check_min_deg: 1.0      # a smaller place turn is made in the transport, unchecked
  turn_settle_s: 0.25          # the hold after the turn lasts what is left of hold_s, at least this
  contact_refresh_steps: 12    # while held, every this many steps (0: never) ...
  contact_refresh_deg: 15.0    # ... the pads' contacts are found afresh if two of them push along lines this far apart: Bullet keeps their normals in the world frame, stale once the hand turns with the object
  bump_gap_m: 0.003            # open fingers pushed this far off their opening on the way down came down on the object: up, home, look again
  drop_gap_m: 0.003            # pads that closed more than this over the transport lost the object: home, look and grasp again ...
  empty_gap_m: 0.001           # ... as do pads nearer than this at its end: nothing between their faces
  turn_slip_gap_m: 0.00075     # a gap change over the turn and the hold above this: turned in the pads, set back down (normal objects: under 0.4 mm)
  release_max_s: 0.25          # the release ends once the pads are open (below), or after this
  release_speed_m_s: 0.05      # ... each finger at most 5 cm/s (3 mm in 60 ms: no kick to a round object) ...
  release_clearance_m: 0.003   # ... open to the gap they held the object with plus 3 mm each side: no drag on the retreat
  release_check_m: 0.01        # the retreat's first 1 cm (fingers opening on to full width), then the fingers' load is read:
  release_load_fraction: 0.3   # ... above 30 % of the weight held, the object is still in the hand ...
  release_load_min_n: 0.2      # ... or above 0.2 N (20 g) whatever was held (an empty hand reads under 1 mN):
  release_retries: 2           # ... back down, open wide, shake and check again, at most twice
  release_shake_deg: 10.0      # ... the shake: the tool turned this far each way about its axis
  open_tolerance_m: 0.001      # open: the pad gap within 1 mm of the commanded opening
  place_approach_m: 0.005      # the place line ends 5 mm above where the held object should touch down ...
  place_overtravel_m: 0.02     # ... then a guarded line goes on down, at most 2 cm below it, ...
  set_down_speed_m_s: 0.05     # ... at 5 cm/s ...
  contact_load_fraction: 0.5   # ... until the fingers' vertical load drops by half the held weight: it is set down, stop
  path_ik_max_error_m: 1.0e-4    # a path sample whose IK misses by more is out of reach ...
  path_ik_max_error_deg: 0.0573  # ... or by more than this (1e-3 rad)
  path_knot_spacing_m: 0.01      # straight lines: IK every 1 cm (and every 5 deg of yaw), a cubic spline between ...
  path_knot_spacing_deg: 5.0
  path_max_deviation_m: 1.0e-5   # ... that keeps every control sample's TCP within 10 um of the line ...
  path_max_deviation_deg: 0.01   # ... and this of its orientation ...
  path_max_refinements: 4        # ... else the knot spacing is halved, at most this often

task:
  detector: paper              # the grasp detector: paper (the paper's, the cell's own path), pca, antipodal, module:callable or path/to/file.py:callable (docs/detectors.md)
  detector_timeout_s: 10.0     # a seam detector taking longer fails that attempt ("detector: took more than 10 s")
  detector_max_grasps: 1000    # a seam detector's grasps past this many (best score first) are dropped before any is located
  trial_timeout_s: 600.0       # a bench trial still running after this is stopped from outside its worker (a detector looping in C, a signal ignored) and failed
  place_pose: {x_m: 0.45, y_m: -0.33, yaw_deg: 0.0}   # the object's footprint centroid goes to x, y (a marked spot), its grasped section along yaw_deg (null: as grasped)
  place_marker_size_m: 0.06    # side of the marked square on the table
  place_marker_rgba: [0.2, 0.6, 1.0, 1.0]   # its colour (visual only, it does not collide)
  place_marker_thickness_m: 0.0005          # its thickness
  lift_min_m: 0.05             # grasp success: lowest point >= 5 cm above the table after the hold
  place_tolerance_m: 0.01      # place success: at rest, footprint centroid within 1 cm of the target
  rest_speed_m_s: 0.01         # an object slower than this is at rest
  rest_wait_s: 1.0             # longest wait for the placed object to come to rest
  max_attempts: 3              # a grasp that fails (not lifted, slipped) is retried: re-capture, re-detect, up to 3 attempts
  retry_exclusion_m: 0.01      # ... each retry grasping at least 1 cm from every failed grasp's place
  retry_wide_open: true        # ... and descending with the approach opening (a pre-shaped grasp that failed may have met the object early)

scene:
  # The simulated cell (world frame: z up, origin at the robot base).
  physics_hz: 240               # fixed time step 1/240 s; simulated time = steps / physics_hz
  solver_iterations: 150        # PyBullet constraint solver iterations per step, at most ...
  solver_residual_threshold: 1.0e-7   # ... fewer once no impulse changes by more (N s; PyBullet's default)
  # While the fingers are open (position control), no robot link touches anything, the object sleeps
  # (below) and the hand and fingers are clear of the table and the object, the arm moves through
  # free space: little solver effort suffices. A grip, a contact or a near approach gets the full
  # effort above (a resting object awake under the cheap solver rocks).
  solver_iterations_free: 30
  solver_residual_threshold_free: 1.0e-4   # (a 15 g finger at 0.1 m/s is 1.5e-3 N s)
  solver_free_margin_m: 0.01    # clear: 1 cm (6 physics steps at 0.4 m/s) between the gripper's box and table or object box
  # The object and the table are plain rigid bodies (maximal coordinates), not one-link multibodies:
  # their contacts with each other then take the rigid-body rows of the solver, not multibody rows
  # (a resting scissors has 60-200 of them). The table always is; the object when this is true.
  object_maximal_coordinates: true
  # An object at rest that the robot does not touch sleeps: the simulator skips its contacts with
  # the table (most of a step's cost for a plate of many convex pieces) until the fingers touch it.
  sleep_at_rest: true
  sleep_speed_m_s: 0.002        # at rest: slower than 2 mm/s ...
  sleep_spin_rad_s: 0.02        # ... turning slower than 0.02 rad/s ...
  sleep_after_steps: 12         # ... for 12 physics steps (50 ms)
  # Once closed, the stalled fingers push with their force limit from lift to place: the impulses
  # converge to it well before PyBullet's 1e-7. 1e-4 N s is 0.1 % of a 20 N pad's impulse per step;
  # against 1e-5 it placed the paper's five and 29 household objects as closely (median 1.70 vs
  # 1.72 mm, 2.45 vs 2.39 mm) for 3 % less CPU a cycle.
  solver_residual_threshold_holding: 1.0e-4
  solver_iterations_holding: 150   # (40 cuts the holding steps' solve by 40 %, untried for success)
  # An object of a few grams between two 20 N pads (MJCF densities of 50 kg/m^3 give a 3 g lemon)
  # is kicked out of the grip at 240 Hz; 4 solver sub-steps a step hold it (the step stays 1/240 s).
  light_object_mass_kg: 0.02     # lighter than this: sub-steps whenever the robot is near or touching
  light_object_substeps: 4
  gravity_mps2: 9.81
  table_size_m: [1.2, 1.0, 0.05]     # the table box: x, y, thickness
  table_center_xy_m: [0.45, 0.0]     # its centre in the world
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
  # Every render is checked before PyBullet makes it: width x height x supersample^2 pixels (the
  # calibration's supersample too; PyBullet segfaults at 32768 x 32768), and about 64 bytes each.
  render_max_pixels: 16777216   # 4096 x 4096 (480 x 480 x 8^2 is 14.7 Mpx)
  render_max_mb: 2048           # memory one render may take, MB
  camera:                       # the camera as mounted: the simulator's ground truth
    width: 480                  # image size, px: 2.2 camera px per work px (detector.work_size 220)
    height: 480
    fov_deg: 30                 # vertical; 0.45 m of table seen from 0.84 m
    near_m: 0.1                 # clipping planes
    far_m: 3.0
    supersample: 1              # samples per pixel side (calibrate renders with calibration.supersample)
    position_m: [0.5, 0.0, 0.84]   # optical centre, world frame
    rpy_deg: [180.0, 0.0, -90.0]   # top-down; image up = world +x, image right = world -y
    # The depth sensor (pipeline/sim/stereo.py): ideal (exact depth), stereo (the keys below) or a
    # device preset, d415 or d435 (Intel RealSense: baseline, focal length, range from the
    # datasheets; README, "Depth sensors"). A stereo camera measures disparity f b / z with a
    # sub-pixel error, so its depth error is z^2 sigma_d / (f b); it has no depth where its second
    # imager cannot see (beside near objects) or out of range. One draw per pixel per frame from
    # the run's seeded generator.
    sensor: ideal
    stereo:
      baseline_m: 0.05          # the D435's
      focal_px: 674.5           # at its native 1280 px width (87 deg): 640 / tan(43.5 deg)
      subpixel_sigma_px: 0.08   # RMS disparity error (Intel: textured scene, projector on)
      subpixel_step_px: 0.03125 # 1/32 px disparity steps
      min_range_m: 0.28
      max_range_m: 10.0
      rgb_noise_sigma: 2.0      # gray levels (an assumption: the datasheet gives none)
      occlusion: true

camera:
  # The camera model the pipeline trusts (K, T_world_cam). null = as mounted (scene.camera);
  # set a value to rehearse a wrong calibration (pickdemo calibrate must then fail).
  fov_deg: null
  position_m: null
  rpy_deg: null
  intrinsics: null             # a calibration's {width, height, fx, fy, ppx, ppy} (RealSense names, px): --calibration FILE sets it
  T_base_cam: null             # a calibration's 4x4 camera pose in the robot base frame (= the world: the arm stands at the origin)

robot:
  description: robots/panda.yaml   # the robot: links, joints, home, limits, fingers
  ik_tolerance_m: 1.0e-6        # Pinocchio IK (pipeline/robot/kinematics.py), path samples and endpoints alike
  ik_tolerance_deg: 1.0e-4
  ik_max_iterations: 100        # damped-least-squares steps per start
  ik_restarts: 16               # pre-grasp / place endpoints: cold restarts from home and the seed
  ik_restart_spread: 0.5        # ... offset by up to this share of each joint's half range
  ik_max_step: 0.3              # largest task-space correction per IK step (norm of the 6-vector, m and rad)
  ik_damping_min: 1.0e-3        # damping lambda^2 = ik_damping_min^2 + ik_damping_gain * |error|^2 ...
  ik_damping_gain: 1.0          # ... keeps singular poses finite and large steps short
  ik_branch_starts: 32          # an endpoint no start reached, or whose IK solution (or the joint move to it) runs an arm
                                # link into the table or the camera: this many further starts, the clear solution nearest the seed wins
  ik_move_samples: 8            # ... the joint move from the seed checked at this many points, its end included
  ik_table_clearance_m: 0.0     # ... arm links (not the gripper, not what is fixed to the base) not below the table top
  ik_camera_clearance_m: 0.05   # ... and no link within 5 cm of the camera's optical centre
  settle_steps: 480             # position-controlled moves (calibrate's touch test): at most this many steps ...
  settle_tolerance_rad: 1.0e-4  # ... until every joint is this close to its target ...
  settle_rest_speed_per_s: 10.0 # ... and slower than this many tolerances per second ...
  settle_solver_residual: 1.0e-7   # ... with the solver run to PyBullet's own residual, not scene's early stop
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
  preshape_clearance_m: 0.004   # the jaws descend open to the object's width under them plus this each side (null: the approach opening)

grasp_choice:
  # Which candidate the cell grasps (pipeline/task/grasp_choice.py). Costs in work pixels of lever.
  rule: robot                   # "paper": steps 15-17
  closing_weight: 0.2           # cost per px of centroid offset along the closing axis
  contact_weight: 1.0           # cost per px of pad width not on the object
  clearance_weight: 0.5         # credit per px of free gap beside the section ...
  clearance_cap_m: 0.005        # ... up to this gap
  min_clearance_m: 0.004        # less free gap beside the section: the next (wider) approach opening is tried first
  inc_weight_m_per_deg: 0.0005  # cost of one degree of |inc|, as metres of lever

perception:
  # RGB-D frame -> object mask (pipeline/perception/segmentation.py): the detector's steps 4-19 run on it.
  source: depth                 # height above the table plane (+ colour); "gray": the paper's step 3 on the image
  min_height_m: 0.0015          # a surface this far above the table is object (thinnest object part 2.5 mm) ...
  noise_k: 4.0                  # ... or 4 x the table's height noise measured after the median (a noisy sensor), if more
  noise_k_low: 2.0              # ... and pixels above 2 x that noise that touch the object join it (thin blades in the noise)
  exact_depth_noise_m: 0.0001   # a depth whose table noise before the median is below this is exact (a render: 0; a D435's 5 fused frames: 0.37 mm)
  edge_passes: 2                # noisy depth: an edge pixel whose own height is nearer the table than the object's leaves it, 2 rings deep
  # The scene is still before a pick: fuse several frames (per-pixel median of the valid depths,
  # mean colour). null: 1 frame with an exact depth (ideal sensor, no depth fault), else noisy_frames.
  frames: null
  noisy_frames: 5
  table_plane: fit              # heights above the table plane fitted to the depth (known: from the camera model's pose)
  fit_stride_px: 4              # plane fit: every 4th pixel along each axis ...
  fit_iterations: 5             # ... refitted 5 times on the inliers of the last fit ...
  fit_inlier_k: 3.0             # ... inliers within 3 robust spreads ...
  fit_inlier_min_m: 0.001       # ... or 1 mm of it
  depth_median_px: 5            # median window over the height map (camera px; 0: none, 3 or 5): depth noise and holes
  min_blob_px: 20               # mask blobs smaller than this (camera px, about 20 mm^2) are noise, not object
  min_solid_blob_px: 6          # ... but under an exact depth, blobs it sees stand up are noise only below this: a renderer's
                                # edge pixels (1-3 px, depth between top and table); a flake on its 1.5 mm edge covers 10-20 px
  close_px: 1                   # closing radius of the flattened mask (camera px)
  colour: true                  # flat parts: colour far from the table's colour model, shadows excluded
  colour_min_distance: 0.15     # least RGB distance (0-1 units, summed over channels) from the table colour ...
  colour_spread_k: 6.0          # ... or this many table colour spreads, if larger
  colour_max_table_spread: 0.05 # colour is off on tables more varied than this (textures)
  shadow_min_scale: 0.2         # the table colour darkened to at least this share is a shadow, not object ...
  shadow_ratio_tolerance: 0.08  # ... when its channel ratios agree within this
  colour_open_px: 1             # opening radius that removes colour specks (camera px)
  table_sample_stride_px: 4     # every n-th pixel along each axis estimates the table's colour model

calibration:
  supersample: 3                # 3 x 3 samples per pixel: anti-aliased edges, sub-pixel corners
  board_squares: [9, 7]         # checkerboard squares (columns, rows)
  board_square_m: 0.03          # side of one square
  board_thickness_m: 0.004      # the board is a thin textured box
  board_texture_px_per_square: 64   # texture resolution of the print
  n_poses: 12                   # one flat on the table (extrinsics reference) + 11 tilted
  max_tilt_deg: 35              # tilted poses: at most this tilt ...
  min_tilt_fraction: 0.7        # ... and at least this share of it
  heading_jitter: 0.25          # tilt axes evenly spread around the vertical, each shifted by up to this share of the spacing
  max_offset_m: 0.06            # board centre at most this far from the view centre
  lift_m: 0.02                  # lowest edge of a tilted board above the table
  pose_attempts: 200            # random draws per tilted pose before the board is declared too large for the view ...
  pose_retry_shrink: 0.97       # ... each draw that leaves the view scaling tilt and offset by this
  corner_window_px: 12          # cornerSubPix half window
  markers_grid: [5, 5]          # flat markers deprojected and touched
  marker_size_m: 0.012          # side of a marker
  marker_height_m: 0.0002       # printed markers: their sides would pull the centroid inwards
  marker_fov_fraction: 0.8      # share of the view the marker grid spans
  marker_gray_max: 0.5          # a pixel darker than this (0-1) belongs to a marker ...
  min_marker_area_fraction: 0.25   # ... and a dark blob of at least this share of a marker's area is one
  marker_blob_pad_px: 2         # a marker's darkness-weighted centroid reads its blob's box grown by this (camera px)
  touch_clearance_m: 0.002      # touch test: pads stop this far above a marker ...
  touch_hover_m: 0.05           # ... approached from this height above the touch pose
  seed: 0                       # seed of the board poses
  max_reprojection_rms_px: 0.1  # pass limits: calibrateCamera's RMS reprojection error ...
  max_intrinsics_rel_error: 0.005   # ... K within 0.5 % (fx, fy, cx, cy) ...
  max_extrinsic_translation_mm: 2.0 # ... T_world_cam within 2 mm ...
  max_extrinsic_rotation_deg: 0.2   # ... and 0.2 deg ...
  max_deprojection_mean_px: 0.5     # ... deprojected markers within half a work pixel on average ...
  max_touch_mm: 2.0                 # ... and touched within 2 mm
  # pickdemo calibrate handeye (pipeline/calibration/handeye_cell.py): eye-to-hand, the camera fixed
  # and a ChArUco board on the flange, facing out along the tool axis; the arm turns it to the camera.
  handeye_board_squares: [6, 5]     # ChArUco squares (columns, rows)
  handeye_square_m: 0.024           # side of one square ...
  handeye_marker_m: 0.018           # ... and of the ArUco marker inside a white one
  handeye_dictionary: DICT_5X5_100  # OpenCV predefined dictionary
  handeye_board_thickness_m: 0.004  # a thin textured plate
  handeye_texture_px_per_square: 96 # texture resolution of the print
  handeye_mount_standoff_m: 0.02    # the board's face this far beyond the TCP along the tool axis
  handeye_poses: 15                 # board poses captured
  handeye_height_m: [0.25, 0.42]    # board centre above the table (low, high) ...
  handeye_max_offset_m: 0.06        # ... at most this far off the camera's axis ...
  handeye_tilt_deg: [20.0, 45.0]    # ... tilted from facing the camera by this (least, most) ...
  handeye_max_roll_deg: 90.0        # ... and turned about its normal by up to this (15-35 deg, 40 deg: T_base_cam off 0.11-0.14 deg on 2 seeds of 10)
  handeye_pose_attempts: 400        # draws per pose (in view, reached by IK) before giving up
  handeye_view_margin_px: 12        # every board corner this far inside the image
  handeye_min_corners: 12           # a view with fewer ChArUco corners found is dropped
  handeye_joint_noise_deg: 0.01     # joint encoder noise (sigma) on the readings the solver gets
  handeye_image_noise_sigma: 0.0    # Gaussian noise on each board image (gray levels, 0-255) over the sensor's own
  handeye_mount_error_mm: 2.0       # the board's true mount off the nominal one by this ...
  handeye_mount_error_deg: 1.0      # ... and turned by this (the solver must find the true one)
  handeye_method: shah              # OpenCV calibrateRobotWorldHandEye method: shah | li
  # K of the chain: factory (the trusted camera model's, as a RealSense reports it) | focal (fx = fy
  # re-estimated from the views, calibrateCamera) | full (fx, fy, cx, cy). Through the 30 deg view a
  # small board pins the focal length to only 0.2-0.6 %, which moves the camera 1-3 mm along its axis.
  handeye_intrinsics: factory
  handeye_supersample: 2            # samples per pixel side of the board renders (calibration.supersample is the check's)
  handeye_depth_scale: 0.001        # calibration.yaml's depth_scale: metres per depth unit (RealSense: 1 mm)
  max_handeye_translation_mm: 2.0   # pass limits: T_base_cam within 2 mm of the truth ...
  max_handeye_rotation_deg: 0.1     # ... and 0.1 deg ...
  max_handeye_mount_mm: 2.0         # ... the board's mount within 2 mm ...
  max_handeye_reprojection_px: 1.0  # ... and the corners reprojected through the solved chain within 1 px RMS (0.01 deg joint noise alone: 0.3-0.5 px)

video:
  # pickdemo run --video: a side camera, rendered headless with TinyRenderer
  fps: 20                       # frames per simulated second
  width: 480                    # frame size, px
  height: 360
  fov_deg: 45                   # vertical field of view
  near_m: 0.05                  # clipping planes
  far_m: 5.0
  eye_m: [1.2, -1.2, 1.0]       # camera position, world frame
  target_m: [0.4, -0.1, 0.25]   # the point it looks at

record:
  # pickdemo record: LeRobot v3.0 episodes of the expert cycle (docs/episodes.md)
  fps: 30                       # frames per simulated second (every round(physics_hz / fps) steps)
  image_size_px: 256            # each camera's frames, square (top: the cell's camera, its view cropped to a square)
  wrist_offset_m: [-0.1, 0.0, -0.05]   # the wrist camera in the TCP frame (z along the fingers, to the object): beside the hand
  wrist_pitch_deg: 35           # tilted about TCP y towards the fingers' tips
  wrist_fov_deg: 70
  near_m: 0.01
  video_crf: 18                 # H.264 quality (libx264, yuv420p; 18: visually lossless)
  video_gop: 2                  # a key frame every 2 frames, as LeRobot's encoder (a reader seeks to any frame quickly)
  max_frames_per_video: 100000  # one camera's frames per mp4 before file-001 (about 1 GB at 256 px)

faults:
  # Faults injected into a cycle (pipeline/task/faults.py), all off here. `pickdemo bench --faults`
  # runs named conditions (presets, below) or KEY=LEVEL grids; `--set faults.KEY=V` works anywhere.
  rgb_noise_sigma: 0.0         # Gaussian noise on the RGB image, gray levels (0-255)
  salt_pepper_fraction: 0.0    # share of pixels turned black or white
  exposure_fraction: 0.0       # brightness gain drawn from U(1 - e, 1 + e)
  depth_noise_m: 0.0           # Gaussian noise on depth, m
  depth_missing_fraction: 0.0  # share of depth pixels lost (NaN)
  camera_pose_mm: 0.0          # the trusted camera model shifted this far in a random direction, mm ...
  camera_pose_deg: 0.0         # ... and turned this much about a random axis, deg
  intrinsics_pct: 0.0          # its focal lengths off by this percent (random sign)
  mass_scale: 1.0              # object mass (and inertia) x this
  friction_scale: 1.0          # object lateral friction x this
  grip_force_scale: 1.0        # gripper force x this
  nudge_m: 0.0                 # the object pushed this far (random direction) after the capture, m
  presets:                     # `bench --faults NAME` (issue 10's default strengths)
    rgb_noise: {rgb_noise_sigma: 8.0}
    salt_pepper: {salt_pepper_fraction: 0.01}
    exposure: {exposure_fraction: 0.25}
    depth_noise: {depth_noise_m: 0.002}
    depth_missing: {depth_missing_fraction: 0.05}
    camera_pose: {camera_pose_mm: 3.0, camera_pose_deg: 0.5}
    intrinsics: {intrinsics_pct: 1.0}
    friction: {friction_scale: 0.6}
    mass: {mass_scale: 2.0}
    grip_force: {grip_force_scale: 0.5}
    nudge: {nudge_m: 0.005}

clear:
  # Several objects on the table and a bin beside it (clear the table: pipeline/objects/scene.py).
  count: 5                     # objects on the table (2-10)
  layout: scattered            # scattered (apart), packed (touching or nearly) or pile (dropped onto each other)
  source: catalog              # catalog: distinct registered objects; primitives: generated primitive_<k>
  catalog_exclude: []          # registered objects never drawn, e.g. [scalpel]
  primitive_seed_range: [0, 1000]   # primitives: k of primitive_<k> drawn from [low, high), distinct
  tries_per_object: 1000       # poses drawn for each object before its scene counts as stuck ...
  scene_restarts: 10           # ... scattered, packed: a stuck scene is drawn again from its first object this often, then refused
  scatter_gap_m: 0.02          # scattered: footprints at least this far apart
  pack_gap_m: 0.002            # packed: each new footprint at most this far from one already placed, not overlapping
  pile_radius_m: 0.03          # pile: centroids drawn within this of the pile's centre ...
  pile_drop_m: 0.02            # ... each released this far above the highest object so far
  settle_max_s: 2.0            # after each drop and at the end, wait at most this for all objects to rest (scene.sleep_*)
  bin_centre_xy_m: [0.40, -0.40]    # bin centre on the table, world x, y: outside the camera's view, within reach
  bin_inner_size_m: [0.30, 0.16]    # inner extent along world x, y (objects go in lengthwise, along x: the spatula is 27 cm)
  bin_wall_height_m: 0.04      # top of the walls above the table (below the palm of a hand grasping at the view's edge)
  bin_inside_depth_m: 0.01     # in the bin: footprint centre over the inner area, lowest point 1 cm below the wall top, at rest
  bin_wall_thickness_m: 0.005  # walls and floor
  bin_reach_max_m: 0.75        # every inner corner at most this far from the robot base (horizontal)
  bin_rgba: [0.2, 0.35, 0.6, 1.0]   # colour of the bin
  # The clearing loop (pipeline/task/clear.py).
  hand_clearance_m: 0.004      # the first object in pick order whose hand passes 4 mm above everything beside the jaws goes next (below locate.hand_clearance_m: the hand's gap over the object's own top)
  pick_rule: cheapest          # next object: cheapest (the cell's grasp cost), highest (top first) or largest
  min_object_px: 60            # a mask region smaller than this (camera px) is not an object
  # Touching objects make one mask region; it is cut where its footprint narrows between two
  # objects (pipeline/perception/touching.py): each at least 8 mm in inscribed radius, the
  # footprint between them under 0.6 of the narrower one's (a bottle's neck, an L's arm: one object).
  split_min_radius_m: 0.008
  split_neck_ratio: 0.6
  max_attempts: 15             # picks per scene at most (3 per object for 5)
  max_consecutive_failures: 2  # ... and the loop ends after 2 failed picks in a row (as vgn)


dataset:                       # pickdemo dataset: labelled grasps (docs/detectors.md, "The dataset")
  grasps_per_scene: 10         # candidates per scene, each executed from the scene's start state: the paper's, pca's, antipodal's best 3, the rest random on the object

report:
  # report.html beside a bench's trials.csv and in every run folder (pipeline/runs/html_report.py).
  # It only shapes the page: a bench --resume does not compare it.
  thumbnail_px: 160            # side of a bench trial's grasp overlay (trials/<key>.png), px
  gallery_failures_max: 60     # the gallery shows every failure up to this many ...
  gallery_successes_max: 24    # ... then a sample of this many successes, spread over the bench
  video_embed_max_mb: 16       # a video up to this size is embedded in report.html, a larger one linked beside it
  picture_embed_max_mb: 16     # a picture of the folder larger than this is left out of report.html (said so)
  max_json_mb: 64              # largest report.json, summary.json, config.json or trial file read back (report, bench --resume)
