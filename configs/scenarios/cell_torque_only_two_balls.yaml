# Two balls at 0.5 m (as two_balls: iiwa 7, seed profile) in the TorqueOnly cell (as cell_torque_only).
include: two_balls.yaml
name: cell_torque_only_two_balls
cell: torque_only
