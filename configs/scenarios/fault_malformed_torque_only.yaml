# fault_malformed in the TorqueOnly cell (drake-iiwa-driver emulated; docs/hardware.md "Measured in the cells").
include: fault_malformed.yaml
name: fault_malformed_torque_only
cell: torque_only
