# The main job (tools/juggler demo): the most balls feasible within the MANUFACTURER profile.
# That is ONE ball at 0.15 m: juggler-feasibility --robot iiwa7 --profile manufacturer (finite-finger-speed
# catch model) finds one ball up to 0.15 m and no 2, 3 or 4 ball pattern: a catching hand's vertical
# acceleration capacity (every joint at its limit) is 15.6 m/s^2, and an N-ball one-hand pattern must turn the
# throw speed around in its empty phase at N g or more (19.6 m/s^2 for two; docs/planner.md).
# PERCEPTION IN THE LOOP: three simulated depth cameras (default noise) -> juggler-perception -> BALL_STATE.
# Figures of this pattern (perception_one_ball; with ground truth one_ball_max / soak_one_ball): README
# "Current figures" and its bench juggling table.
include: base.yaml
name: demo
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: perception
balls: 1
height_m: 0.15
duration_s: 60
seed: 1
noise: 1
