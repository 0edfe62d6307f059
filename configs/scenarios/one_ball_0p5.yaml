# One ball at 0.5 m, iiwa 7, manufacturer profile, ground truth.
# INFEASIBLE under the manufacturer profile: `juggler-feasibility --robot iiwa7 --profile manufacturer
# --contact instant` gives one ball up to 0.25 m (beat 0.88 s, dwell 0.43 s; binding joint 2 acceleration),
# above that the catch velocity exceeds joint 2's 98 deg/s (1.71 rad/s). The planner says so on
# PLANNER_STATUS ("pattern infeasible") and holds the arm; the run is kept to show it (no catches expected).
# The planner refuses it (catch: joint 2 speed) and holds; bench juggling reports the envelope.
include: base.yaml
name: one_ball_0p5
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.5
duration_s: 20
seed: 1
noise: 0
