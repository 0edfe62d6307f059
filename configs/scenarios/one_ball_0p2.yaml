# One ball at 0.2 m (apex above the throw point), iiwa 7, manufacturer profile, ground-truth ball states.
# Feasible: juggler-feasibility --robot iiwa7 --profile manufacturer --contact instant gives one ball up to
# 0.25 m there (binding: joint 2 acceleration; above: joint 2 catch speed).
# Measured (13:4x, build-juggling, `juggler-run one_ball_0p2 --seconds N`): 3-5 catches in a row (10-20 s), 0 limit violations; then a drop (re-plan: catch point out of reach).
include: base.yaml
name: one_ball_0p2
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 0
