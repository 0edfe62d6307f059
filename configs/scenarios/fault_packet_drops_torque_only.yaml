# fault_packet_drops in the TorqueOnly cell (drake-iiwa-driver emulated; docs/hardware.md "Measured in the cells").
include: fault_packet_drops.yaml
name: fault_packet_drops_torque_only
cell: torque_only
