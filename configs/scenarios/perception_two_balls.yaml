# Two balls with perception in the loop (iiwa 7, seed profile: the manufacturer profile has no two-ball pattern;
# `juggler-feasibility`), the default depth noise. As two_balls.yaml but the planner takes BALL_STATE from
# juggler-perception (three simulated depth cameras) instead of the simulator's ground truth.
include: base.yaml
name: perception_two_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: perception
balls: 2
height_m: 0.5
duration_s: 20
seed: 1
noise: 1
