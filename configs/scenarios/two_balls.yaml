# Two balls, iiwa 7, SEED profile, ground truth.
# The manufacturer profile has no two-ball pattern (feasibility, instant contact): with the 3 deg lateral
# offset the two flights pass 40 mm apart (< 2 radii + 10 mm margin = 50 mm), and with 12 deg the throw
# velocity exceeds joint 2's speed limit. Under the seed profile: 2.35 m, beat 1.09 s, dwell 0.80 s,
# binding joint 2 torque (here a lower apex, which the planner fits with its own dwell).
# Measured (13:4x, build-juggling, `juggler-run two_balls --seconds N`): 15 s: 0 catches; the planner launches only ONE ball (no multi-ball start yet) and its first catch fails on joint 2 torque.
include: base.yaml
name: two_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 2
height_m: 0.75
duration_s: 20
seed: 1
noise: 0
