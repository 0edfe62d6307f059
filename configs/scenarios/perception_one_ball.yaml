# One ball at the manufacturer envelope (0.15 m) with perception in the loop (depth cameras -> juggler-perception ->
# BALL_STATE), iiwa 7, manufacturer profile, default depth noise.
# Measured (session 3, final: controller --lockstep and the catch opening restored before each catch):
# `juggler-run perception_one_ball --seconds 60`: 52 catches, max 42 in a row, 1 drop, 0 limit violations.
# Before those two fixes (session 3, build-perc, `juggler-run perception_one_ball --seconds 60 --lcm-url 'udpm://...?ttl=0&recv_buf_size=4194304'`,
# three runs): 25-31 catches, at most 5 in a row, 10-13 drops (each followed by a relaunch), 32-35 re-plans after a
# release, 0 limit violations; 20 s: 6-9 catches, 3 in a row. Session 2 state: 0 catches. docs/planner.md, "With
# perception in the loop": the drops and what is left.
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
