# fault_controller_kill in the TorqueOnly cell (drake-iiwa-driver emulated; docs/hardware.md "Measured in the cells").
include: fault_controller_kill.yaml
name: fault_controller_kill_torque_only
cell: torque_only
