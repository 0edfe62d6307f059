# `tools/juggler demo --seed`: the richest pattern that juggles physically under the seed's own assumptions:
# its arm limits (10 rad/s, 300 Nm, 50 rad/s^2) and its gripper (`seed`: Drake's WSG position PD), two balls
# at 0.5 m, ground truth as in the seed. The seed's three balls do not run: with fingers that take time to
# close there is no three-ball pattern under any profile (joint 6 or joint 2 at the catch), and the seed's
# instantaneous contact is no catch a gripper can make (the ball reaches the grasp point from the palm's
# side; docs/planner.md). `tools/juggler demo --seed` prints the envelope that says so before it runs.
include: base.yaml
name: demo_seed
robot: iiwa7
profile: seed
gripper: seed
mode: lockstep
ball_source: truth
balls: 2
height_m: 0.5
duration_s: 60
seed: 1
noise: 0
