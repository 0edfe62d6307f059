# The process graph every scenario runs (included by the scenario files; their keys win).
# Arguments may use ${robot} ${profile} ${gripper} ${ball_radius_m} ${contact} ${mode} ${balls} ${height_m} ${duration_s} ${seed} ${ball_source}
# ${noise} ${out} ${driver} ${app} ${controller_config} ${wsg_driver} (from `cell`) ${wsg_loop_ms}
# ${gripper_loop_ms} (the WSG driver loop as the controller is told it: ${wsg_loop_ms} in the driver cells, 0 in
# the sim cell) ${config_dir} (the configs/ folder) ${bin_dir} (the folder of the juggler binaries) ${lcm_url}
# (every process gets it explicitly; `run` and
# `launch` give each run a private UDP port of its own unless --lcm-url or $LCM_DEFAULT_URL names one; isolation
# is by port, since udpm binds the port: two multicast groups on the same port hear each other) ${lab_url} (the lab
# bus: the next port unless --lab-lcm-url or $JUGGLER_LAB_LCM_URL names one; docs/tools.md "Two buses")
# ${camera_url} (the robot bus's camera port: two ports up unless --camera-lcm-url or $JUGGLER_CAMERA_LCM_URL
# names one; udpm hands every datagram of a port to every socket on it, so the images ride a port that only
# perception and the recorder listen to).
# Two buses: the robot bus carries what a real cell has (the drivers' channels, the cameras on their own port,
# the robot side's own channels); the lab bus what exists only because the world is simulated (SIM_*, BALL_TRUTH, IIWA_FRI_STATE and the
# lockstep handshakes, LOCKSTEP_ACK). The robot side subscribes on the robot bus only; it publishes LOCKSTEP_ACK to
# the lab bus (--lockstep-lcm-url) only when started for lockstep.
# The simulator is the lab: besides the robot's drivers and cameras, it relays the true balls as BALL_STATE (source
# truth) and feeds the balls the planner asks for (BALL_FEED_REQUEST); the robot side (controller, planner,
# perception) reads no simulator channel. The simulator's clean exit after duration_s ends the run. In lockstep every process that must see each instant
# (controller, planner, perception) is a registered participant (docs/sim.md).
robot: iiwa7
profile: manufacturer
gripper: wsg50                # gripper profile: wsg50 (data sheet) | seed (Drake's WSG model) | ideal (closes in <= 5 ms)
ball_radius_m: 0.02           # squash balls
contact: windows              # the planner's contact model: windows (finite finger speed) | instant (the seed's)
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 0
cell: sim                     # sim (ideal FRI client) | torque_only | torque (drake-iiwa-driver emulated; docs/hardware.md)
# wsg_loop_ms: 50             # the driver cells: drake-schunk-driver's loop period (stock 50); the sim cell's WSG is ideal
processes:
  - name: sim
    when: {ball_source: truth}
    cmd: [juggler-sim, --robot, "${robot}", --profile, "${profile}", --gripper, "${gripper}",
          --ball-radius, "${ball_radius_m}", "--${mode}", --seed, "${seed}",
          --balls, "${balls}", --duration, "${duration_s}", --participants, "controller,planner",
          --truth-ball-states, --feeder, --driver, "${driver}", --app, "${app}", --wsg-driver, "${wsg_driver}",
          --wsg-loop-ms, "${wsg_loop_ms}", --lcm-url, "${lcm_url}", --lab-lcm-url, "${lab_url}"]
    ends_run: true
  - name: sim
    when: {ball_source: perception}
    cmd: [juggler-sim, --robot, "${robot}", --profile, "${profile}", --gripper, "${gripper}",
          --ball-radius, "${ball_radius_m}", "--${mode}", --seed, "${seed}",
          --balls, "${balls}", --duration, "${duration_s}", --participants, "controller,planner,perception",
          --cameras, --camera-noise, "${noise}",
          --camera-lcm-url, "${camera_url}", --feeder, --driver, "${driver}", --app, "${app}",
          --wsg-driver, "${wsg_driver}", --wsg-loop-ms, "${wsg_loop_ms}", --lcm-url, "${lcm_url}",
          --lab-lcm-url, "${lab_url}"]
    ends_run: true
  - name: controller
    cmd: [juggler-controller, --config, "${controller_config}", --robot, "${robot}", --profile, "${profile}",
          "--${mode}", --rt, ignore, --gripper-loop-ms, "${gripper_loop_ms}", --lcm-url, "${lcm_url}",
          --lockstep-lcm-url, "${lab_url}"]
    restart: on-failure
  - name: planner              # height_m is the apex above the throw point; --launch asks for the balls
    cmd: [juggler-planner, --robot, "${robot}", --profile, "${profile}", --gripper, "${gripper}",
          --ball-radius, "${ball_radius_m}", --contact, "${contact}", --balls, "${balls}",
          --apex, "${height_m}", --ball-source, "${ball_source}", --lockstep-ack, --launch,
          --lcm-url, "${lcm_url}", --lockstep-lcm-url, "${lab_url}"]
    restart: on-failure
  - name: perception
    when: {ball_source: perception}
    cmd: [juggler-perception, --noise, "${noise}", --ball-radius, "${ball_radius_m}", --lockstep-participant, perception,
          --cell-config, "${controller_config}",
          --lcm-url, "${lcm_url}", --camera-lcm-url, "${camera_url}", --lockstep-lcm-url, "${lab_url}"]
    restart: on-failure
