# One ball at 0.15 m (as one_ball_max) in the Torque cell: juggler-sim emulates drake-iiwa-driver with KUKA's
# Torque app (5 ms, joint impedance on the robot; docs/hardware.md), the controller runs on configs/cells/torque.yaml.
include: cell_torque_only.yaml
name: cell_torque
cell: torque
