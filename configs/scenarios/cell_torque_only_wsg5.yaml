# One ball at 0.15 m in the TorqueOnly cell (as cell_torque_only) with drake-schunk-driver's loop at 5 ms
# instead of its stock 50 ms (the usleep in its main loop): a command is picked up 0-5 ms after it arrives and
# the status comes once a loop. The controller is told the loop and sends gripper commands half of it early.
# Figures: docs/hardware.md "The WSG driver's loop".
include: cell_torque_only.yaml
name: cell_torque_only_wsg5
wsg_loop_ms: 5
