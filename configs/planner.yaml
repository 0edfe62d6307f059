# juggler-planner: the juggling planner (daemon/planner, docs/planner.md).
process:
  robot: iiwa7                 # iiwa7 | iiwa14 (or a robot .yaml)
  profile: manufacturer        # manufacturer | seed
  ball_source: truth           # BALL_STATE of this source: truth (relayed by the simulator) | perception
  lcm_url: ""                  # "": $LCM_DEFAULT_URL, else LCM's default (--lcm-url overrides)
  splice_lead_s: 0.01          # a new plan starts this long after the newest IIWA_STATUS
  release_settle_s: 0.01       # wait after a release before taking the ball state
  max_future_s: 0.005          # ball states further ahead of the robot clock are rejected
  max_age_s: 0.2
  max_ball_speed_mps: 15
  workspace_radius_m: 4
  status_period_s: 0.1
  launch_first_ball: false     # ask the simulator to launch a ball to the gripper once waiting
  launch_apex_m: 0.1          # [m] apex of that ball above the catch point (0: the pattern apex); low: a slow
                               # first catch, which the hand reaches from rest
  launch_offset_m: [0, 0.25, -0.35]   # [m] launch point relative to the catch point (below: a longer flight)
  settle_sigma_m: 0.005        # plan a catch from a ball state (first catch, after a release) once its covariance
                               # puts the predicted catch point within this (1-sigma, worst axis; truth: at once) ...
  settle_lead_s: 0.28          # ... or once the catch is this close (plan with what there is)
  settle_first_lead_s: 0.5     # the same for the first catch of a launched ball: from rest the arm needs the whole
                               # flight (0.32-0.37 s: often infeasible, joint 6 acceleration): plan at once, refine
  release_prior_sigma: [0.003, 0.03, 0.015, 0.1]  # [m, m/s across (x, y), m, m/s along z] spread of a thrown
                               # ball's flight about the planned one at its nominal catch (measured, aim corrected:
                               # 1-5 mm across, 5-17 mm along z, the release timing): a measured flight (perception)
                               # is combined with it; [0, 0]: measured flights alone
  launch_prior_sigma: [0.005, 0.05]   # [m, m/s] the same for the launched ball, at the launcher (the flight asked
                               # for; a launcher repeats to about this, the simulator exactly); [0, 0]: off
  refine_tolerance_m: 0.005    # re-plan a catch when newer ball states move its point this much (perception)
  refine_min_lead_s: 0.12      # ... while the catch is at least this far ahead
  refine_period_s: 0.03        # ... at most this often
  relaunch_delay_s: 0.5        # after a drop (when launching): stop, wait, back to the catch posture, launch again

# windows: finite finger speed (the WSG's): the ball stays between the pads while the fingers close, and
#   leaves them when they open with the hand falling behind it (`tolerance:` below; docs/planner.md "Method")
# instant: the seed's model, position and velocity matched at one instant with qdd = 0 (the ball then
#   bounces off the decelerating palm in the simulator); kept to reproduce the seed's heights
contact: windows

# Comfortable joint configurations [deg] (the seed's forward-kinematics approach) per contact model; the
# catch posture is the throw posture turned about joint 1 (a lateral offset: 12 deg keeps 3 balls apart
# in the air; 3 deg under the manufacturer limits, where only one ball is feasible anyway).
# Found by scans (docs/planner.md). instant: arm reaching forward, gripper tilted 20 deg (the seed's
# heights under the seed profile). windows: the upper arm 10 deg above horizontal, the elbow bent 30 deg
# (the forearm grazes the floor less often at the bottom of the dwell than with joint 2 at 90 deg).
configurations:
  instant:
    manufacturer:
      throw_deg: [0, 90, 0, -20, 0, -90, 0]
      catch_deg: [3, 90, 0, -20, 0, -90, 0]
    seed:
      throw_deg: [0, 90, 0, -20, 0, -90, 0]
      catch_deg: [12, 90, 0, -20, 0, -90, 0]
    datasheet:
      throw_deg: [0, 90, 0, -20, 0, -90, 0]
      catch_deg: [3, 90, 0, -20, 0, -90, 0]
  windows:
    throw_deg: [0, 80, 0, -30, 0, -90, 0]
    catch_deg: [3, 80, 0, -30, 0, -90, 0]
    # 2+ balls: the upper arm 15 deg above horizontal, the elbow bent 50 deg, the gripper tilted 20 deg off
    # vertical (q6 = tilt - q2 + q4), the catch 9 deg aside (the flights pass 84 mm apart). In the posture above
    # the hand's horizontal acceleration (the velocity product of the fast vertical catch, ~10 m/s^2 along x)
    # falls on joint 6 alone; here joints 2 and 4 share it. Found by a posture scan for two balls under the
    # seed profile (docs/planner.md "Two balls").
    several_balls:
      throw_deg: [0, 75, 0, -50, 0, -105, 0]
      catch_deg: [9, 75, 0, -50, 0, -105, 0]

ball: {radius_m: 0.02, mass_kg: 0.024}

pattern: {balls: 1, apex_m: 0.15, dwell_s: 0.5}   # the highest one-ball throw of the iiwa 7 under the manufacturer profile (windows)

gripper:
  open_width_mm: 50            # waiting for a ball: 5 mm clearance each side of the 40 mm ball
  release_width_mm: 90         # letting a ball go: 25 mm each side while it rises out of the fingers
  grip_width_mm: 34            # closing target (the fingers stop on the ball at 40 mm and squeeze)
  release_gap_mm: 6            # the released ball is free once the fingers have opened this much
  force_n: 10                  # [N] a light grip: squeezed at 40 N the ball kicked sideways when let go (landing sd
                               # 5.5 -> 4.1 mm); the dwell's sideways load is ~0.3 N (docs/planner.md "Two balls")
  latency_s: 0.002             # from the command to finger motion; how the fingers then move is the gripper
                               # profile's (configs/robots/wsg50.yaml, --gripper)

optimiser:
  degree: 5
  knot_spacing_s: 0.02         # [s] finer: a tighter hull. Bench re-plans solved: 0.04 67 %, 0.02 91 %, 0.015 94 %
                               # (0.015: the seed profile's 2 m pattern breaks the torque margin)
  min_intervals: 12            # at least this many knot intervals per segment: a short re-plan segment (the 0.13 s to a
                               # two-ball catch) with knots every 0.02 s has too loose a hull (docs/planner.md "Two balls")
  w_length: 1.0                # the seed's sum of squared control-point differences
  w_accel_s2: 0.01             # plus this weight on the acceleration control points
  repair: true                 # re-solve joints whose KKT solution breaks a hull limit
  solver: qp                   # qp (dual active-set QP, exact) | slsqp (NLopt, budget below)
  qp_max_iterations: 500       # per joint
  nlopt_max_evals: 300         # slsqp, per joint
  nlopt_max_time_s: 0.002      # slsqp, per joint: a real-time budget (the result is checked anyway)
  torque_check_dt_s: 0.004
  min_free_s: 0.04
  stop_durations_s: [0.4, 0.7, 1.0, 1.5, 2.5]

# tilt_weight 0: the translational Jacobian only (as the seed); keeping the gripper axis fixed (0.3) leaves
# the manufacturer profile no one-ball pattern with the windows model
ik: {null_gain: 2.0, tilt_weight: 0.0, max_iterations: 60}

margins:
  velocity_scale: 0.97         # share of the profile's limits the optimiser may use
  acceleration_scale: 0.97
  torque_scale: 0.97
  range_margin_deg: 5
  separation_margin_m: 0.01    # balls in flight keep 2 radii + this apart
  # every link capsule and the gripper body keep this above the floor (the robot description's mount.height_m
  # below the base: the arm stands on a pedestal); < 0: not enforced (measured only). docs/planner.md "Floor"
  floor_clearance_m: 0.05

# windows model. Catch: over the closing window the ball stays within catch_box_mm of the grasp point (grasp
# frame: x the fingers' closing axis, y across the pads, z the gripper axis): 5 mm clearance each side at the
# 50 mm opening, the 22 mm pads, 12 mm above the palm. The hand's acceleration at the middle of the window may use
# box_share of that (a relative acceleration a held for w/2 moves the ball a w^2 / 8). Release
# (release_free_ms > 0, the default): over a window this long centred on the throw instant the hand moves with
# the ball (its acceleration g, within the catch box) while the grip lets go; the fingers start opening one
# release window (their time to the release gap) before the window's end, where the pads free the ball.
# Without it the ball, squeezed while the hand still accelerated, left 4-12 % slower than the hand (the
# "release velocity error"); with 30 ms: 0.6 % (docs/planner.md). release_free_ms: 0 is the old instantaneous
# release: the pads let go at the throw instant and the hand decelerates release_decel_mps2 more than g along
# the gripper axis (+- release_box_mps2; both used only then). For clear_s before a catch window and after a
# release the ball must not touch the palm or fingers (after a release, fingers opening at their speed).
tolerance: {catch_box_mm: [4, 8, 10], box_share: 0.8, accel_share: 0.9, release_decel_mps2: 2, release_box_mps2: [2, 2, 3], clear_s: 0.1, release_free_ms: 30}

# Aim correction: a thrown ball measured in flight that reaches the catch height off the nominal point shows
# the release's systematic error (the fingers' push, tracking lag); gain x offset / flight is added to the
# hand's release velocity correction (at most max_mps), so that the next balls leave with the nominal velocity.
# centre_max_mm: the throws aim at the middle of the catch offsets the re-plans absorb (at most this far from the
# catch point per axis; 0: at the catch point). Two balls: -6.2 mm along x (the return leaves joint 6 room only
# toward -x); one ball: where the re-plans absorb as much either way, at the catch point.
aim: {gain: 0.5, max_mps: 0.15, centre_max_mm: 15}

catch: {window_s: 0.03, candidates: 5, accept_ratio: 1.0}   # catch time +- window_s, tried in turn; the first using <= accept_ratio
# of every limit is taken (1.0: the first feasible; 0.9 seeks margin at ~3x the solve time)
