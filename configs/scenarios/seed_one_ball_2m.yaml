# One ball at 2 m under the seed profile, iiwa 7, ground truth (the seed's highest throw).
# Feasible there (feasibility, instant contact: up to 2.35 m, beat 2.58 s, dwell 1.20 s, binding joint 2
# torque); INFEASIBLE under the manufacturer profile (0.25 m at most).
# With the windows model it is above the envelope and the planner refuses it (README "The seed's claims").
include: base.yaml
name: seed_one_ball_2m
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 1
height_m: 2.0
duration_s: 30
seed: 1
noise: 0
