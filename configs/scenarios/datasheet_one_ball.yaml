# One ball under the `datasheet` profile: KUKA's speed and torque limits, no acceleration cap beyond what the
# torques give (configs/robots/iiwa7.yaml), the WSG 50's data sheet, ground truth. The envelope there
# (`juggler-feasibility --robot iiwa7 --profile datasheet`) is the manufacturer profile's height, 0.15 m, at
# twice the cadence (beat 0.65 s, dwell 0.30 s against 1.40 / 1.05 s): joint 2's speed at the catch binds
# above it, not an acceleration.
include: base.yaml
name: datasheet_one_ball
robot: iiwa7
profile: datasheet
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 60
seed: 1
noise: 0
