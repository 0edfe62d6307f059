# Fault: juggler-controller stalls (SIGSTOP) for 1 s of wall time at 6.3 s of simulated time while
# juggling (between a catch and its throw, the ball held), then goes on (SIGCONT): a process swapped out or
# starved. Until the timeout the robot applies the last command, as KUKA's FRI and drake-iiwa-driver's
# torque-only mode do: a stall in the ~50 ms before a catch near joint 2's speed limit trips the robot's own
# speed monitoring (seen: 1 of 6 runs at 6.0 s, joint 2 1.71 rad/s > 1.71), which brakes the arm and latches until
# an operator's reset (docs/controller.md "A stalled controller"). The simulator stops waiting for it after 3
# lockstep timeouts and runs on; the FRI command timeout (50 ms) engages the brakes, as on the robot. Back, the
# controller sees the robot braked (its status has no interpolator position) and the robot clock jumped: it drops the plan that ran on and
# latches the braked pose (tracking that plan pulled the arm into a joint-6 speed fault, latched until an
# operator's reset: seen before the fix). The robot takes commands again, the planner sees the controller
# re-latched and starts over (back to the catch configuration, a new ball). One ball at 0.15 m as one_ball_max.
# Survived when the run ends normally, nothing crashed, no limit violation, the brakes engaged during the stall,
# the robot commands again at the end without a fault, the controller re-latched, and juggling resumed.
include: base.yaml
name: fault_controller_stall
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
  - kind: pause
    process: controller
    at_sim_s: 6.3
    seconds: 1.0
