# The main job (tools/juggler demo): the most balls feasible within the MANUFACTURER profile.
# That is ONE ball at 0.15 m: juggler-feasibility --robot iiwa7 --profile manufacturer (finite-finger-speed
# catch model) finds one ball up to 0.15 m and no 2, 3 or 4 ball pattern: a catching hand's vertical
# acceleration capacity (every joint at its limit) is 15.6 m/s^2, and an N-ball one-hand pattern must turn the
# throw speed around in its empty phase at N g or more (19.6 m/s^2 for two; docs/planner.md).
# Ball states from GROUND TRUTH: with perception in the loop (perception_one_ball) the arm juggles but only
# 3-5 in a row so far (the estimate 0.25 s before the catch is good to 3-5 mm against a +-4 mm catch box).
# Measured (session 3, `juggler-run demo --seconds 600`): 560 catches in a row, 0 drops, 0 limit violations.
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
