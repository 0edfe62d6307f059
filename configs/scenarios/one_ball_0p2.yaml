# One ball at 0.2 m (apex above the throw point), iiwa 7, ground-truth ball states. With the finite-finger-
# speed catch model the manufacturer profile reaches 0.15 m only (one_ball_max), so this runs under the SEED
# profile, which reaches 0.25 m (`juggler-feasibility --robot iiwa7 --profile seed`: 0.2 m feasible).
include: base.yaml
name: one_ball_0p2
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 0
