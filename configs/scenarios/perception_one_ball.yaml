# One ball at 0.2 m with perception in the loop (depth cameras -> juggler-perception -> BALL_STATE),
# iiwa 7, manufacturer profile, default depth noise.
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
