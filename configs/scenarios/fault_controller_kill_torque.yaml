# fault_controller_kill in the Torque cell (drake-iiwa-driver emulated with KUKA's Torque app, 5 ms).
include: fault_controller_kill.yaml
name: fault_controller_kill_torque
cell: torque
