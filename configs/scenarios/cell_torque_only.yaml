# One ball at 0.15 m (as one_ball_max) in the TorqueOnly cell: juggler-sim emulates drake-iiwa-driver
# --torque_only with KUKA's TorqueOnly app (1 ms, zero joint impedance; docs/hardware.md), the controller
# runs on configs/cells/torque_only.yaml; drake-schunk-driver is emulated in front of the WSG at its stock 50 ms
# loop (wsg_loop_ms).
include: base.yaml
name: cell_torque_only
cell: torque_only
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
