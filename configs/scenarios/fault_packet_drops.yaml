# Fault: 1 % of IIWA_STATUS packets not sent and 1 % of IIWA_COMMAND packets ignored by the
# simulator (juggler-sim --drop-fraction 0.01, seeded); one ball at 0.15 m (the manufacturer envelope) as one_ball_max.
# Survived when the run ends normally with no crash, no limit violation, no brakes and no controller fault,
# the clock and the planner go on and packets were dropped both ways.
include: base.yaml
name: fault_packet_drops
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
faults:
  - kind: packet_drops
    fraction: 0.01
