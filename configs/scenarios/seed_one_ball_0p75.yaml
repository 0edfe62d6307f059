# One ball at 0.75 m under the seed profile (the seed's joint limits), iiwa 7, ground truth.
# Feasible there (feasibility, instant contact: one ball up to 2.35 m, binding joint 2 torque);
# INFEASIBLE under the manufacturer profile (0.25 m at most).
# Measured (13:4x, build-juggling, `juggler-run seed_one_ball_0p75 --seconds N`): 15 s: 1 catch, then a drop (not yet diagnosed).
include: base.yaml
name: seed_one_ball_0p75
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.75
duration_s: 20
seed: 1
noise: 0
