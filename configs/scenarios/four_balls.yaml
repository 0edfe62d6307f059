# Four balls, iiwa 7: INFEASIBLE under BOTH profiles (juggler-feasibility, instant contact):
# manufacturer: the flights pass 14 mm apart (< 50 mm) / joint 2 speed; seed: joint 2 position range
# (the beat left for one hand at 4 balls needs a wider throw-catch swing than joint 2's range allows).
# Kept under the seed profile to show the planner's refusal (PLANNER_STATUS "pattern infeasible").
# The planner refuses it and says why in PLANNER_STATUS ("pattern infeasible"); bench juggling reports the envelope.
include: base.yaml
name: four_balls
robot: iiwa7
profile: seed
mode: lockstep
ball_source: truth
balls: 4
height_m: 2.0
duration_s: 20
seed: 1
noise: 0
