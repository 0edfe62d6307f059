# A cell on two computers: the simulator and the controller on one (the robot computer), the planner on the
# other (a planning / perception computer), joined by a network link. Here the second computer is the network
# namespace juggler_cell_b, joined to this one by a veth pair; the bus crosses the link with ttl=1. The test
# (tests/tools_run, TwoHostsOverAVethLinkJuggle) makes the namespace and the link, gives the run a URL on its own
# group (routed over the link) and removes both afterwards. One ball at 0.15 m, as one_ball_max.
include: base.yaml
name: two_hosts
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.15
duration_s: 20
seed: 1
noise: 0
processes:
  - name: sim
    cmd: [juggler-sim, --robot, "${robot}", --profile, "${profile}", "--${mode}", --seed, "${seed}",
          --balls, "${balls}", --duration, "${duration_s}", --participants, "controller,planner",
          --truth-ball-states, --feeder, --lcm-url, "${lcm_url}", --lab-lcm-url, "${lab_url}"]
    ends_run: true
  - name: controller
    cmd: [juggler-controller, --robot, "${robot}", --profile, "${profile}", "--${mode}", --rt, ignore,
          --lcm-url, "${lcm_url}", --lockstep-lcm-url, "${lab_url}"]
    restart: on-failure
  - name: planner              # on the other computer
    cmd: [ip, netns, exec, juggler_cell_b, "${bin_dir}/juggler-planner", --robot, "${robot}", --profile,
          "${profile}", --balls, "${balls}", --apex, "${height_m}", --ball-source, "${ball_source}",
          --lockstep-ack, --launch, --lcm-url, "${lcm_url}", --lockstep-lcm-url, "${lab_url}"]
    restart: on-failure
