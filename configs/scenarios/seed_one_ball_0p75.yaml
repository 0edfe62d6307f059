# One ball at 0.75 m under the seed profile (the seed's joint limits), iiwa 7, ground truth.
# Feasible there (feasibility, instant contact: one ball up to 2.35 m, binding joint 2 torque);
# INFEASIBLE under the manufacturer profile (0.25 m at most).
# With the windows model it is above the envelope and the planner refuses it; with `contact: instant` and
# `gripper: ideal` the ball reaches the grasp point from the palm's side (qdd = 0 at the catch), strikes the
# gripper and drops; a catch from the open side needs joint 6 at 1.59x its seed limit (docs/planner.md).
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
