# The seed's lowest throw with the seed's own limits and gripper: one ball at 0.2 m, iiwa 7, the seed arm
# profile and the `seed` gripper (Drake's WSG position PD: a catch closes in 24 ms in MuJoCo), ground truth,
# the finite-finger-speed catch. The envelope there: one ball up to 0.20 m (binding joint 6's range), two
# balls up to 0.55 m (`tools/juggler feasibility --robot iiwa7 --profile seed --gripper seed`).
include: base.yaml
name: seed_one_ball_0p2
robot: iiwa7
profile: seed
gripper: seed
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 0
