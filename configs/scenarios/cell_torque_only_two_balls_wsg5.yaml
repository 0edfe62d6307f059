# Two balls at 0.5 m (as cell_torque_only_two_balls: iiwa 7, seed profile, the TorqueOnly cell) with
# drake-schunk-driver's loop at 5 ms: the loop two balls need (the stock 50 ms scatters the releases by
# +-25 ms, which the two-ball throw does not forgive). Figures: docs/hardware.md "The WSG driver's loop".
include: cell_torque_only_two_balls.yaml
name: cell_torque_only_two_balls_wsg5
wsg_loop_ms: 5
