# Fault: noisy ball states. juggler-sim has no ground-truth noise option, so the ball states come
# from perception in the loop with twice the default depth-noise model on every camera (juggler-sim
# --camera-noise 2, juggler-perception --noise 2); one ball at 0.15 m as perception_one_ball.
# Survived when the run ends normally with no crash, no limit violation and no brakes, the clock and the
# planner go on and perception publishes ball states to the end.
include: base.yaml
name: fault_ball_noise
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
  - kind: ball_noise
    scale: 2
