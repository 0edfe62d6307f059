# Fault: the ball's velocity at every RELEASE perturbed, relative and isotropic, sigma 2 %
# (juggler-sim --release-sigma 0.02, docs/sim.md "Faults"); one ball at 0.15 m (the manufacturer envelope) as one_ball_max.
# Survived when the run ends normally with no crash and no limit violation, the clock and the planner go on
# and at least one release was perturbed (summary.json faults.list[0]).
include: base.yaml
name: fault_release_perturbed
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
  - kind: release_perturbed
    sigma: 0.02
