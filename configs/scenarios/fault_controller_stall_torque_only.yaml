# fault_controller_stall in the TorqueOnly cell (drake-iiwa-driver emulated; docs/hardware.md "Measured in the cells").
include: fault_controller_stall.yaml
name: fault_controller_stall_torque_only
cell: torque_only
