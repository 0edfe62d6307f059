# Fault: juggler-perception stopped (SIGTERM) at 6 s of simulated time and started again at once;
# perception in the loop, one ball at 0.15 m as perception_one_ball.
# Survived when the run ends normally with no crash and no limit violation, perception runs again at the end
# and publishes PERCEPTION_STATUS, the clock and the planner go on, and the controller kept the arm.
include: base.yaml
name: fault_perception_restart
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: perception
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 1
faults:
  - kind: restart
    process: perception
    at_sim_s: 6
