# Soak: one ball at 0.15 m, lockstep, 30 minutes of simulated time, as one_ball_max. juggler-run
# samples every process's resident memory (VmRSS) every second of wall time; ok needs every process to grow
# at most 1 MB from the end of its 30 s warm-up (or a quarter of its life, if shorter) to its end (summary.json
# memory) and no drop.
# `tools/juggler run soak_one_ball` (about 30 min of simulated time), or `--seconds 120` for a check.
# Current figures: README "Current figures".
include: base.yaml
name: soak_one_ball
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 1800
seed: 1
noise: 0
max_drops: 0
memory:
  max_growth_mb: 1
  warmup_s: 30
