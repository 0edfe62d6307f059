# Schunk WSG 50 on the iiwa flange, in the flange frame (z out of the flange, fingers slide along x).
# Stroke 0-110 mm, finger speed 5-420 mm/s, grip force 5-80 N (data sheet). The ball is held with its
# centre at `grasp_point`, between the finger pads.
name: wsg50
body: {mass: 0.988, com: [0, 0, 0.036], inertia: [0.0012, 0.0016, 0.0022, 0, 0, 0], half_size: [0.073, 0.025, 0.036]}
finger: {mass: 0.05, half_size: [0.008, 0.011, 0.03], base_z: 0.072}   # each finger box; pads face inward
grasp_point: [0, 0, 0.104]        # [m] held ball centre in the flange frame
stroke_mm: [0, 110]
speed_mm_s: [5, 420]
force_n: [5, 80]
acceleration_mm_s2: [100, 5000]
nominal_opening_mm: 110           # opening at which the fingers are lumped into link 7 for KDL

# Gripper profiles: how the fingers move to a commanded opening (daemon/common/finger_motion.hpp). The
# simulator's finger servo and the planner's catch and release windows both take the selected one (--gripper).
# Servo gains act on each finger's position (half the opening) and speed; forces are per finger.
profiles:
  wsg50:                        # the data sheet (default): 420 mm/s, 5000 mm/s^2 finger to finger
    reference: trapezoid
    speed_mm_s: 420
    acceleration_mm_s2: 5000
    servo_kp_n_m: 5000
    servo_kd_ns_m: 30
  seed:                         # the seed report's gripper: Drake's WSG model, a position PD on the opening with
    reference: step             # kp 200 N/m and kd 5 N s/m (x2 per finger here), a 40 N force limit, no speed cap
    servo_kp_n_m: 400
    servo_kd_ns_m: 10
    force_max_n: 40
  ideal:                        # fingers that close a catch in at most 5 ms: what the seed's instant contact stands for.
    reference: trapezoid        # A stiff servo (stable at the 1 ms physics step: kp dt^2 / m = 1, kd dt / m = 0.8)
    speed_mm_s: 4000            # with the WSG's 80 N while the fingers move; the commanded force limits the squeeze
    acceleration_mm_s2: 2000000
    servo_kp_n_m: 50000
    servo_kd_ns_m: 40
    drive_force_n: 80
