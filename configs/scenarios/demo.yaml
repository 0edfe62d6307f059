# The main job (tools/juggler demo): the most balls feasible within the MANUFACTURER profile.
# That is ONE ball: juggler-feasibility --robot iiwa7 --profile manufacturer --contact instant finds one
# ball up to 0.25 m and no 2, 3 or 4 ball pattern (the flights pass 40 / 22 / 14 mm apart with the 3 deg
# lateral offset the joint 2 speed limit allows; 50 mm needed), and the finite-finger-speed `windows`
# contact model finds none at all (joint 4 acceleration in the catch window).
# Ball states from GROUND TRUTH: the perception loop (perception_one_ball) has not yet been shown to catch
# in closed loop; the ground-truth loop is the one measured (see docs/planner.md "Closed loop").
# Measured (13:4x, build-juggling, `juggler-run demo --seconds N`): 15 s: 4 in a row, 0 violations.
include: base.yaml
name: demo
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 60
seed: 1
noise: 0
