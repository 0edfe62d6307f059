# The main job (tools/juggler demo): the most balls feasible within the MANUFACTURER profile.
# That is ONE ball at 0.15 m: juggler-feasibility --robot iiwa7 --profile manufacturer (finite-finger-speed
# catch model) finds one ball up to 0.15 m and no 2, 3 or 4 ball pattern (the flights pass 40 / 21 / 14 mm
# apart with the 3 deg lateral offset the joint 2 speed limit allows; 50 mm needed).
# Ball states from GROUND TRUTH: the perception loop (perception_one_ball) has not yet been shown to catch
# in closed loop; the ground-truth loop is the one measured (see docs/planner.md "Closed loop").
# Measured (`juggler-run demo --seconds 600`): 572 catches, max 81 in a row, 29 drops (each followed a failed
# re-plan, mostly "to catch: acceleration limit of joint 6"; the planner relaunches the ball), 0 limit violations.
include: base.yaml
name: demo
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 60
seed: 1
noise: 0
