# Fault: juggler-controller killed with SIGKILL at 6 s of simulated time and NOT restarted. The
# simulator stops waiting for it after 3 lockstep timeouts, the FRI command timeout (50 ms) runs out and the
# brakes engage, as on the robot (docs/sim.md "Clock"); one ball at 0.15 m (the manufacturer envelope) as one_ball_max.
# Survived when the run ends normally (the simulator reaches its duration), no other process crashed, no
# limit violation, the brakes engaged after the kill and held the arm (every joint slower than 1e-3 rad/s
# and within 1 mrad from 0.2 s after engagement to the end), the clock and the planner go on.
include: base.yaml
name: fault_controller_kill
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
    process: controller
    signal: KILL
    at_sim_s: 6
    restart: false
