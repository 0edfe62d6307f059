# Two balls, iiwa 7, SEED profile, ground truth.
# The manufacturer profile has no two-ball pattern (feasibility, instant contact): with the 3 deg lateral
# offset the two flights pass 40 mm apart (< 2 radii + 10 mm margin = 50 mm), and with 12 deg the throw
# velocity exceeds joint 2's speed limit. Under the seed profile: 2.35 m, beat 1.09 s, dwell 0.80 s,
# binding joint 2 torque (here a lower apex, which the planner fits with its own dwell).
# The windows (finite finger speed) model has two balls under the seed profile from 0.40 to 0.55 m in
# their own posture (planner.yaml configurations.windows.several_balls); the planner launches the first ball and
# feeds the second onto the pattern's flight.
# The throws aim at the middle of what the re-plans absorb, a re-plan keeps clear of the ball just
# thrown, a 10 N grip, finer knots on short segments; the dwell chosen for room (0.225 s, beat 0.432 s)
# (docs/planner.md "Two balls"; figures: README "Current figures").
include: base.yaml
name: two_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 2
height_m: 0.5                 # two balls exist from 0.40 to 0.50 m (seed profile, windows)
duration_s: 20
seed: 1
noise: 0
