# fault_planner_kill in the TorqueOnly cell (drake-iiwa-driver emulated; docs/hardware.md "Measured in the cells").
include: fault_planner_kill.yaml
name: fault_planner_kill_torque_only
cell: torque_only
