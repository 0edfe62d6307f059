# One ball at 0.2 m with perception in the loop (depth cameras -> juggler-perception -> BALL_STATE),
# iiwa 7, manufacturer profile, default depth noise.
# Measured (13:4x, build-juggling, `juggler-run perception_one_ball --seconds N`): 10 s: 0 catches; perception gave 35 ball states, 22 mm RMS (too few, too coarse to catch).
include: base.yaml
name: perception_one_ball
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: perception
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 1
