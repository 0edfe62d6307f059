# Cell: the iiwa under drake-iiwa-driver --torque_only with KUKA's TorqueOnly app (FRI TORQUE mode at 1 ms,
# joint stiffness and damping 0: the overlay is all the robot gets besides its own gravity compensation), the
# controller's configuration for that cell (docs/hardware.md). The gains carry what the robot-side impedance
# carried in the simulator's ideal cell (configs/controller.yaml: its kp + the robot's stiffness, its kd + the
# robot's damping), so the loop is as stiff as there, now closed entirely through the bus.
# Flags override: --config, --robot, --profile, --lcm-url, --rt.
robot: iiwa7                 # configs/robots/<robot>.yaml
profile: manufacturer        # limit profile of the robot file: manufacturer | seed
period_us: 1000              # [us] FRI period the watchdog expects

gains:                       # PD on the tracking error, added to the inverse-dynamics feed-forward
  kp_nm_per_rad: [1400, 1400, 900, 900, 400, 200, 100]
  # kd of joints 3, 5, 7 kept low: higher values made the low-inertia wrist modes (3/5/7 turning against
  # each other near a stretched wrist) oscillate at the 1 kHz Nyquist rate until the robot faulted on joint
  # 5 speed (seen in lockstep juggling, move to the catch posture).
  kd_nms_per_rad: [60, 60, 20, 35, 7, 6, 1]

dynamics:
  robot_compensates_gravity: true   # FRI torque mode: the robot adds g(q) itself, the overlay excludes it
  evaluate_at: measured             # measured: M(q) qdd_des + C(q, qd) qd; desired: all at the spline state
  held_mass_kg: 0.024               # [kg] ball at the grasp point while the gripper holds one
  held_radius_m: 0.02               # [m]
  # The robot side's joint-impedance damping (as configured on the robot / in sim.yaml fri.damping_nms_rad):
  # it damps the measured velocity, so the overlay adds D qd_des to keep a moving arm on its plan.
  robot_damping_nms_per_rad: [0, 0, 0, 0, 0, 0, 0]   # the TorqueOnly app damps nothing

tolerances:
  splice_position_rad: 0.002        # a splice may not jump more than this in q ...
  splice_velocity_rad_s: 0.02       # ... in qd ...
  splice_acceleration_rad_s2: 0.5   # ... and in qdd
  range_margin_rad: 0.035           # [rad] kept inside the hard joint ranges (2 deg)
  limit_tolerance: 0.0              # fraction over the profile's speed / acceleration accepted: none (never loosen a limit)
  tracking_error_fault_rad: 0.02    # |desired - measured| beyond this while tracking: the robot does not follow; fault, stop

timeouts:
  status_ms: 50                     # no IIWA_STATUS for this long: stop commanding, re-latch on return
  plan_stale_s: 10                  # no PLAN for this long while tracking: come smoothly to rest
  plan_max_past_s: 0.1              # a PLAN starting earlier than this before the robot clock is rejected
  plan_max_future_s: 10             # ... or later than this after it
  first_command_after_s: 0.5        # [s] of statuses before the first command (drake-iiwa-driver exits on one within 0.25 s)

stop:
  acceleration_fraction: 0.5        # smooth stop uses at most this fraction of the profile's acceleration
  min_duration_s: 0.2

faults:
  history_cycles: 500               # cycles written to the dump file on a fault
  dump_dir: /tmp                    # juggler-controller-fault-<utime>.csv
  dump_interval_s: 10               # [s] robot time: at most one dump per interval (a fault repeated every cycle
                                    # is one episode; a stalled controller once wrote 8729 files in 2 min)

status:
  rate_hz: 50                       # CONTROLLER_STATUS rate (50..100)

realtime:
  priority: 80                      # SCHED_FIFO priority
  cpu: 1                            # CPU affinity (-1: none)
  lock_memory: true                 # mlockall

lcm:
  url: ""                           # empty: $LCM_DEFAULT_URL, else LCM's default (udpm://239.255.76.67:7667?ttl=0)

gripper:                            # the cell's WSG driver: how it speaks of the opening, when commands go (perception reads it too)
  base_offset_mm: 7                 # drake-schunk-driver: base separation = finger gap + 7 mm (110 vs 103 mm fully open)
  driver_loop_ms: 50                # drake-schunk-driver's loop (stock 50 ms); commands go out half a loop early,
                                    # so each acts within +-25 ms of its time (juggler-controller --gripper-loop-ms overrides)
