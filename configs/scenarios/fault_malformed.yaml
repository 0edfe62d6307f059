# Fault: juggler-inject publishes malformed messages (random bytes, wrong fingerprints, truncated,
# NaN/Inf, out-of-range values, wrong sizes) on every project channel at 2000 msg/s for 3 s of wall time,
# from 4 s of simulated time, while one ball is juggled as in one_ball_max. The run lasts 60 s simulated so that
# the injector ends well before it at lockstep speeds up to about 18x real time (here 7-10x without the flood).
# Survived when the run ends normally, no process crashed or was restarted and all are alive at the end,
# no limit violation, the clock and the planner go on, and the rejection counters of the simulator
# (SIM_STATUS), the controller (messages and plans rejected) and the planner (ball states rejected) rose.
include: base.yaml
name: fault_malformed
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 60
seed: 1
noise: 0
faults:
  - kind: malformed
    at_sim_s: 4
    seconds: 3
    rate: 2000
    seed: 7
