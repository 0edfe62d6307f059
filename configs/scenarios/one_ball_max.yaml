# The highest one-ball throw of the iiwa 7 under the manufacturer profile: 0.25 m
# (`juggler-feasibility --robot iiwa7 --profile manufacturer --contact instant`: beat 0.88 s, dwell 0.43 s,
# binding joint 2 acceleration; above 0.25 m the catch velocity exceeds joint 2's speed limit).
# Measured (13:4x, build-juggling, `juggler-run one_ball_max --seconds N`): 15 s: 4 in a row, 0 violations; drop after 'catch point out of reach (IK error 0.066 m)'.
include: base.yaml
name: one_ball_max
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.25
duration_s: 20
seed: 1
noise: 0
