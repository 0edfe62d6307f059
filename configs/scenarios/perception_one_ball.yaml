# One ball at 0.2 m with perception in the loop (depth cameras -> juggler-perception -> BALL_STATE),
# iiwa 7, manufacturer profile, default depth noise.
# Measured (session 2, build-perc, `juggler-run perception_one_ball --seconds 10 --lcm-url 'udpm://...?ttl=0&recv_buf_size=4194304'`
# with two SIM_CONTROL LAUNCH_TO_GRIPPER at 3.5 and 6.5 s, since the planner being reworked launched none): 0 catches
# (planner); perception 601 BALL_STATE (60 per simulated s), flight RMS 3.7-4.8 mm (0.17 mm with noise: 0), no
# spurious estimates (docs/perception.md, "Closed loop"). Before: "35 ball states, 22 mm" were 35 summary samples.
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
