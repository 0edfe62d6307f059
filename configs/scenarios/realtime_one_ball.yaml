# One ball at 0.15 m (the manufacturer envelope), real time at 1 kHz (the simulator paced to the wall clock), iiwa 7, manufacturer
# profile, ground truth.
include: base.yaml
name: realtime_one_ball
robot: iiwa7
profile: manufacturer
mode: realtime
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
