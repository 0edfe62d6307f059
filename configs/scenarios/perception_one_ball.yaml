# One ball at the manufacturer envelope (0.15 m) with perception in the loop (depth cameras -> juggler-perception ->
# BALL_STATE), iiwa 7, manufacturer profile, default depth noise.
# Figures: README "Current figures" (bench juggling table). What the planner does with an estimated ball:
# docs/planner.md "With perception in the loop".
include: base.yaml
name: perception_one_ball
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: perception
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 1
