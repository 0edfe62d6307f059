# juggler-sim: the FRI-like MuJoCo simulator of the iiwa + WSG 50 + balls (docs/sim.md).
# Every key below is required unless marked optional; unknown keys are errors.
robot: iiwa7                  # configs/robots/<robot>.yaml: iiwa7 | iiwa14 (or a path to a .yaml)
profile: manufacturer         # limit profile in the robot file: manufacturer | seed
initial_q_deg: [0, 30, 0, 60, 0, 30, 0]   # [deg] elbow bent, gripper pointing up
seed: 1                       # launcher noise; same seed => identical ball states (lockstep)
lcm_url: ""                   # optional; empty = LCM default (udpm://239.255.76.67:7667?ttl=0)
timestep_s: 0.001             # [s] physics step (<= 1 ms; the FRI period is a whole number of steps)
contact_timeconst_s: 0.005    # [s] MuJoCo contact time constant (raised to 0.8 timestep / damping ratio if lower: stability)
floor: true                   # optional

clock:
  mode: realtime              # realtime | lockstep
  period_us: 1000             # FRI period: 1000, 2000 or 5000
  wsg_status_period_us: 5000  # optional: SCHUNK_WSG_STATUS period (drake-schunk-driver publishes every 50 ms)
  lockstep_timeout_s: 0.2     # [s] wall clock: step on without an answer after this
  lockstep_drop_after: 3      # consecutive timeouts before a participant is no longer waited for
  participants: [controller]  # controller answers with IIWA_COMMAND(utime == t); others with LOCKSTEP_ACK
  duration_s: 0               # [s] of sim time, 0 = run until killed

fri:
  command_timeout_ms: 50      # [ms] sim time without a command in COMMANDING_ACTIVE -> brakes, monitoring
  start_guard_s: 0.25         # [s] commands this soon after the first status are ignored (drake-iiwa-driver)
  command_max_age_ms: 10      # optional: [ms] a command answering an older status is late and ignored (a stalled client)
  steady_commands: 5          # consecutive periods with a command before COMMANDING_ACTIVE
  stiffness_nm_rad: [600, 600, 400, 400, 200, 100, 50]     # TORQUE mode joint impedance; all 0 = torque-only
  damping_nms_rad: [20, 20, 10, 10, 4, 2, 0.5]
  position_stiffness_nm_rad: [2000, 2000, 1500, 1500, 800, 400, 200]   # POSITION mode servo
  position_damping_nms_rad: [60, 60, 40, 30, 10, 5, 1]
  speed_fault_factor: 1.0     # fault (brakes) when |qd| > factor * profile speed limit
  position_margin_rad: 0.0    # optional: commanded positions may exceed the joint range by this

driver:                       # optional: the FRI client the robot talks to (docs/sim.md "Drivers"); --driver / --app override
  model: ideal                # ideal (the simulator's own: command timeout, brakes) | drake_iiwa_driver (emulated)
  app: torque_only            # drake_iiwa_driver's KUKA app: torque_only (1 ms) | torque | position (5 ms); sets clock.period_us
  start_command_guard_s: 0.25 # a command this soon after the driver's first status makes it exit
  command_expire_s: 0.05      # torque_only: a command older than this gives way to the driver's hold PD
  ext_trq_limit_nm: [60, 60, 60, 30, 12, 12, 6]   # |external torque| above this on a joint: the driver exits
  restart_fri: false          # false: after the session re-entered commanding the driver holds and ignores LCM
  clock_sync_samples: 200     # statuses stamped utime -1 while the driver's host-clock filter settles
  host_clock_offset_s: 0      # host clock minus robot clock (sim time); the status utime is the host clock
  velocity_cutoff_hz: 40      # the driver's velocity low-pass (designed for a 5 ms step whatever the app)
  # The driver's hold PD is Kp [1000, 1000, 1000, 500, 500, 500, 500], Kd [50, 50, 50, 50, 35, 35, 35]. The
  # simulated arm has no rotor inertia (a real iiwa's reflected rotor inertia dominates its wrist): joint 7's
  # inertia here is 0.0036 kg m^2, and Kd 35 applied once per 1 ms period (Kd dt / I = 9.7) diverges within
  # 40 ms (joint 7 speed fault, measured). Joints 5-7 get gains this model can carry (Kd dt / I <= 0.5).
  hold_kp_nm_rad: [1000, 1000, 1000, 500, 500, 500, 200]
  hold_kd_nms_rad: [50, 50, 50, 50, 10, 20, 1.5]

wsg:                          # the finger servo is the gripper profile's (configs/robots/wsg50.yaml, --gripper)
  initial_opening_mm: 110
  initial_force_n: 40

wsg_driver:                   # optional: the WSG's LCM client (docs/sim.md "drake-schunk-driver emulated"); --wsg-driver / --wsg-loop-ms override
  model: ideal                # ideal (every command at once, the finger gap published) | drake_schunk_driver (emulated)
  loop_ms: 50                 # the driver's sleep after each pass (stock usleep(50000)): status rate, command pick-up
  gripper_update_ms: 20       # the WSG pushes width, speed and force this often (the driver's kUpdatePeriodMs)
  force_deadband_n: 5         # a command is sent on when its force is this far off the measured one (or it reverses a move)
  base_offset_mm: 7           # base separation minus finger gap (~110 vs ~103 mm fully open, the WSG's hard fingers)
  max_force_n: 120            # commanded force capped here (the WSG 50's overdrive force)
  home_at_start: true         # home (close, then open) before listening to LCM
  home_timeout_s: 4           # the driver waits this long for each homing reply
  home_settle_ms: 100         # emulation: a homing leg replies after the fingers rested this long ...
  home_rest_speed_mm_s: 1     # ... at or below this speed
  home_force_n: 40            # emulation: the force of the homing moves
  speed_from_pushes: true     # emulation: the speed the gripper pushes is its opening's change since the last push
                              # (a squeezed ball's fingers vibrate at up to 150 mm/s over micrometres here) ...
  speed_resolution_mm_s: 0.1  # ... rounded to this: the WSG at rest on a ball reports 0, so its force reads < 0

balls:                        # squash balls
  count: 3
  radius_m: 0.02
  mass_kg: 0.024
  restitution: 0.5
  friction: 1.0

launcher:                     # SIM_CONTROL LAUNCH_TO_GRIPPER throws from here to the grasp point
  position: [0.0, 1.5, 0.8]   # [m] world; +y faces the open side of the gripper (fingers close along x)
  flight_time_s: 0.6
  noise_mps: 0.01             # [m/s] seeded noise on each velocity component

events:                       # optional
  catch_ms: 20
  release_ms: 10
  catch_speed_mps: 0.2         # [m/s] the ball moves against the grasp point at most this fast on average over catch_ms
  contact_hold_ms: 5           # a finger touched this recently still counts (the squeezing fingers' contacts flicker)

faults:                       # optional, all 0 (off) by default (docs/sim.md "Faults")
  drop_status_fraction: 0     # share of IIWA_STATUS not sent (seeded by `seed` and the status utime)
  drop_command_fraction: 0    # share of IIWA_COMMAND received and ignored (seeded by `seed` and the command utime)
  release_velocity_sigma: 0   # relative std dev of a ball's velocity at RELEASE (0.02 = 2 % of its speed, isotropic)

cameras: []                   # optional: {name, pos, lookat, fovy_deg, width, height, rate_hz}
