# Three balls with perception in the loop, iiwa 7, SEED profile (no three-ball pattern exists under the
# manufacturer profile: see three_balls.yaml), default depth noise.
# No three-ball pattern exists with finite finger speed (docs/planner.md "Three balls"): the planner refuses it.
include: base.yaml
name: perception_three_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: perception
balls: 3
height_m: 2.0
duration_s: 20
seed: 1
noise: 1
