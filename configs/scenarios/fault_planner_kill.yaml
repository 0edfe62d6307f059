# Fault: juggler-planner killed with SIGKILL at 6 s of simulated time and started again at once
# by the supervisor (a planned restart); one ball at 0.15 m (the manufacturer envelope) as one_ball_max.
# Survived when the run ends normally with no crash and no limit violation, the planner exited by the
# signal, runs again at the end and publishes PLANNER_STATUS, the clock goes on, and the controller kept the
# arm (no brakes, no controller fault).
include: base.yaml
name: fault_planner_kill
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
faults:
  - kind: kill
    process: planner
    signal: KILL
    at_sim_s: 6
    restart: true
