# Three squash-size (40 mm) balls, iiwa 7, SEED profile, ground truth.
# The manufacturer profile has none (feasibility: the flights pass 22 mm apart with its 3 deg offset; speed
# joint 2 with 12 deg). Seed profile: up to 2.30 m, beat 0.56 s, dwell 0.30 s, binding joint 2 torque.
# No three-ball pattern exists with finite finger speed under any profile of the map (docs/planner.md):
# the planner refuses it.
include: base.yaml
name: three_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 3
height_m: 2.0
duration_s: 20
seed: 1
noise: 0
