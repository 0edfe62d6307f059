# The process graph every scenario runs (included by the scenario files; their keys win).
# Arguments may use ${robot} ${profile} ${mode} ${balls} ${height_m} ${duration_s} ${seed} ${ball_source}
# ${noise} ${out} ${config_dir} (the configs/ folder) ${lcm_url} (juggler-run --lcm-url, else $LCM_DEFAULT_URL, else
# LCM's default group: every process gets it explicitly, so a run on a private group cannot cross-talk).
# The simulator's clean exit after duration_s ends the run. In lockstep every process that must see each instant
# (controller, planner, perception) is a registered participant (docs/sim.md).
robot: iiwa7
profile: manufacturer
mode: lockstep
ball_source: truth
balls: 1
height_m: 0.2
duration_s: 20
seed: 1
noise: 0
processes:
  - name: sim
    when: {ball_source: truth}
    cmd: [juggler-sim, --robot, "${robot}", --profile, "${profile}", "--${mode}", --seed, "${seed}",
          --balls, "${balls}", --duration, "${duration_s}", --participants, "controller,planner",
          --lcm-url, "${lcm_url}"]
    ends_run: true
  - name: sim
    when: {ball_source: perception}
    cmd: [juggler-sim, --robot, "${robot}", --profile, "${profile}", "--${mode}", --seed, "${seed}",
          --balls, "${balls}", --duration, "${duration_s}", --participants, "controller,planner,perception",
          --cameras, --camera-noise, "${noise}", --lcm-url, "${lcm_url}"]
    ends_run: true
  - name: controller
    cmd: [juggler-controller, --robot, "${robot}", --profile, "${profile}", "--${mode}", --rt, ignore,
          --lcm-url, "${lcm_url}"]
    restart: on-failure
  - name: planner              # height_m is the apex above the throw point; --launch throws the first ball
    cmd: [juggler-planner, --robot, "${robot}", --profile, "${profile}", --balls, "${balls}",
          --apex, "${height_m}", --ball-source, "${ball_source}", --lockstep-ack, --launch,
          --lcm-url, "${lcm_url}"]
    restart: on-failure
  - name: perception
    when: {ball_source: perception}
    cmd: [juggler-perception, --noise, "${noise}", --lockstep-participant, perception,
          --lcm-url, "${lcm_url}"]
    restart: on-failure
