# The highest one-ball throw of the iiwa 7 under the manufacturer profile with the finite-finger-speed
# catch model: 0.15 m (`juggler-feasibility --robot iiwa7 --profile manufacturer --apex-step 0.025`: beat
# 0.85 s with dwell 0.5 s; binding joint 2 acceleration; above it the ball no longer stays between the pads
# while the fingers close, see docs/planner.md).
# Measured (`juggler-run demo --seconds 600`): 572 catches, max 81 in a row, 29 drops (each followed a failed
# re-plan, mostly "to catch: acceleration limit of joint 6"; the planner relaunches the ball), 0 limit violations.
include: base.yaml
name: one_ball_max
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
