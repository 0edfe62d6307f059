# Depth cameras (read by juggler-sim to render them, and by juggler-perception for their intrinsics and
# extrinsics: both derive the pinhole model from this one section, see docs/perception.md) and perception.
cameras:
  enabled: false            # juggler-sim renders and publishes CAMERA_<name> only when true (--cameras on)
  rate_hz: 60               # [Hz] simulation clock
  depth_format: uint16_mm   # uint16_mm (Drake's default) or float32_m
  rgb: false                # also publish RGB (needed by perception.segmentation: color)
  max_depth_m: 6.0
  noise:                    # stereo-like: sigma = sigma_coeff_per_m * z^2, holes at edges and grazing angles
    enabled: true
    sigma_coeff_per_m: 0.002
    grazing_cos_min: 0.2
    edge_jump_m: 0.03
    edge_drop_prob: 0.5
    dropout_prob: 0.003
    seed: 1
  ball_geom_prefixes: [ball]                                  # geoms/bodies labelled 'ball' (2)
  robot_body_prefixes: [iiwa, link, wsg, gripper, finger]     # bodies (and descendants) labelled 'robot' (1)
  list:                     # RealSense-like: 58 deg vertical FOV, 320x240, around the workspace centre
    - {name: front, pos: [2.0, 0.0, 1.3], lookat: [0.4, 0.0, 1.1], fovy_deg: 58, width: 320, height: 240}
    - {name: left,  pos: [-0.4, 1.3856, 1.3], lookat: [0.4, 0.0, 1.1], fovy_deg: 58, width: 320, height: 240}
    - {name: right, pos: [-0.4, -1.3856, 1.3], lookat: [0.4, 0.0, 1.1], fovy_deg: 58, width: 320, height: 240}

perception:
  segmentation: label       # label (the simulator's label image) or color (HSV on RGB, as a real camera)
  ball_label: 2
  hsv: {h: [5, 25], s: [120, 255], v: [80, 255]}   # orange balls, OpenCV ranges (H 0..180)
  open_px: 0                # morphological opening of the mask (colour mode: 1 removes speckle)
  erode_px: 0
  ball_radius_m: 0.02
  camera_timeout_s: 0.1     # a camera silent this long is reported not ok and no longer waited for
  gripper_ball_width_tol_mm: 8  # holding a ball: closed within this of its diameter ...
  gripper_min_force_n: 2        # [N] ... and squeezing (closed on nothing, the WSG stops at its target, no force)
  remove_gripper_points: true
  merge_distance_m: 0.025
  min_blob_pixels: 4
  seed: 1
  fit: {inlier_threshold_m: 0.008, ransac_iterations: 40, gauss_newton_iterations: 8, min_points: 4}
  tracker:
    accel_noise_mps2: 0.3     # [m/s^2] white-acceleration process noise in free flight: drag of a squash ball at
                              # 2-5 m/s is 0.06-0.4 m/s^2, the simulator has none; 3.0 (before) kept ~4 frames of
                              # memory, velocity errors 40-70 mm/s and a predicted catch point 7-15 mm off 0.2 s ahead
    min_meas_sigma_m: 0.0007
    gate_chi2: 25
    gate_distance_m: 0.2
    reacquire_dv_mps: 6.0     # a ball off its gate (a bounce), within this velocity change of its prediction ...
    reacquire_max_gap_s: 0.1  # ... and seen this recently, keeps its id
    confirm_hits: 3
    max_coast_s: 0.3
    init_velocity_sigma_mps: 4.0
    release_velocity_sigma_mps: 0.5  # a ball the gripper lets go: its velocity is the hand's only roughly (measured:
                                     # 0.24 m/s off, 51 ms before the pads let go); the first flight detections set it
    release_position_sigma_m: 0.005  # ... and its position too: the held offset comes from detections the fingers half
                                     # hide (measured 4 mm off); tighter, the first detections become a velocity error
    held_radius_m: 0.04
    quality_window: 30
    publish_max_coast_s: 0.1  # tracks unseen for longer are kept (for re-association) but not published
    floor_z_m: -0.4           # predictions stop on the floor (the robot base stands 0.4 m above it: mount.height_m)
