#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>

#include "tools/launch/scenario.hpp"
#include "tools/launch/supervisor.hpp"

using namespace juggler::launch;

namespace {
ProcessSpec sh(const std::string& name, const std::string& script, Restart r = Restart::kNever,
               bool ends = false) {
  ProcessSpec p;
  p.name = name;
  p.argv = {"/bin/sh", "-c", script};
  p.restart = r;
  p.ends_run = ends;
  return p;
}
}  // namespace

TEST(Supervisor, CleanEndOfRunStopsTheOthers) {
  Supervisor s({sh("sim", "sleep 0.3; exit 0", Restart::kNever, true), sh("controller", "sleep 30")}, {}, "");
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 0) << out.reason;
}

TEST(Supervisor, FailureNamesTheProcess) {
  Supervisor s({sh("sim", "sleep 30", Restart::kNever, true), sh("planner", "sleep 0.2; exit 3")}, {}, "");
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_EQ(out.failed_process, "planner");
  EXPECT_NE(out.reason.find("status 3"), std::string::npos) << out.reason;
}

TEST(Supervisor, RestartsOnFailureUpToTheLimit) {
  const std::string counter = "/tmp/juggler_test_restarts";
  std::remove(counter.c_str());
  auto p = sh("perception", "echo x >> " + counter + "; exit 1", Restart::kOnFailure);
  p.max_restarts = 2;
  Supervisor s({sh("sim", "sleep 30", Restart::kNever, true), p}, {}, "");
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_EQ(out.failed_process, "perception");
  EXPECT_EQ(out.restarts.at("perception"), 2);
  std::ifstream in(counter);
  int lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 3);  // first start + 2 restarts
}

TEST(Supervisor, InjectedKillIsRestartedAndRecorded) {
  const std::string counter = "/tmp/juggler_test_fault";
  std::remove(counter.c_str());
  FaultSpec f;
  f.at_s = 0.3;
  f.process = "planner";
  f.signal = SIGKILL;
  Supervisor s({sh("sim", "sleep 1.0; exit 0", Restart::kNever, true),
                sh("planner", "echo started >> " + counter + "; sleep 30")},
               {f}, "");
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 0) << out.failed_process << " " << out.reason;
  ASSERT_EQ(out.faults_injected.size(), 1u);
  EXPECT_EQ(out.restarts.at("planner"), 0);  // planned restart, not a failure
  std::ifstream in(counter);
  int lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 2);
}

TEST(Scenario, BadKeysAreNamed) {
  const std::string f = "/tmp/juggler_bad_scenario.yaml";
  std::ofstream(f) << "name: x\nballs: 7\nprocesses: []\n";
  try {
    load_scenario(f);
    FAIL();
  } catch (const juggler::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("balls"), std::string::npos) << e.what();
  }
  std::ofstream(f) << "name: x\nbals: 2\nprocesses: []\n";
  try {
    load_scenario(f);
    FAIL();
  } catch (const juggler::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bals"), std::string::npos) << e.what();
  }
}

TEST(Scenario, SubstitutesVariablesAndIncludes) {
  std::ofstream("/tmp/juggler_base.yaml")
      << "robot: iiwa14\nprocesses:\n  - {name: sim, cmd: [juggler-sim, --robot, "
         "'${robot}', --seed, '${seed}'], ends_run: true}\n"
         "  - {name: perception, cmd: [juggler-perception], when: {ball_source: perception}}\n";
  std::ofstream("/tmp/juggler_top.yaml") << "include: juggler_base.yaml\nname: top\nseed: 42\n";
  const auto s = load_scenario("/tmp/juggler_top.yaml");
  ASSERT_EQ(s.processes.size(), 1u);  // perception only with ball_source: perception
  EXPECT_EQ(s.processes[0].argv[2], "iiwa14");
  EXPECT_EQ(s.processes[0].argv[4], "42");
  EXPECT_TRUE(s.processes[0].ends_run);
}

namespace {
// A one-process scenario with `keys`, its command `cmd` (a YAML list); the process's argument values (every
// second word after the program, the options' values) joined by spaces.
std::string scenario_values(const std::string& file, const std::string& keys, const std::string& cmd) {
  std::ofstream(file) << "name: s\n" << keys << "processes:\n  - {name: p, cmd: " << cmd << "}\n";
  const auto a = load_scenario(file).processes.at(0).argv;
  std::string out;
  for (std::size_t i = 2; i < a.size(); i += 2) out += (out.empty() ? "" : " ") + a[i];
  return out;
}
}  // namespace

TEST(Scenario, TheDriverCellsRunTheWsgDriverAtTheirLoopAndTheSimCellTheIdealWsg) {
  // the controller is told the same loop (it sends gripper commands half of it early), 0 for the ideal WSG
  auto argv = [](const std::string& keys) {
    return scenario_values("/tmp/juggler_wsg_scenario.yaml", keys,
                           "[juggler-sim, --wsg-driver, '${wsg_driver}', --wsg-loop-ms, '${wsg_loop_ms}', "
                           "--gripper-loop-ms, '${gripper_loop_ms}']");
  };
  EXPECT_EQ(argv("cell: torque_only\n"), "drake_schunk_driver 50 50");  // the stock loop
  EXPECT_EQ(argv("cell: torque\nwsg_loop_ms: 5\n"), "drake_schunk_driver 5 5");
  const std::string ideal = argv("cell: sim\n");
  EXPECT_EQ(ideal.substr(0, 5), "ideal");
  EXPECT_EQ(ideal.substr(ideal.rfind(' ') + 1), "0");
  for (const char* bad : {"cell: sim\nwsg_loop_ms: 20\n", "cell: torque_only\nwsg_loop_ms: 0\n"}) {
    try {
      argv(bad);
      ADD_FAILURE() << bad;
    } catch (const juggler::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("wsg_loop_ms"), std::string::npos) << e.what();
    }
  }
}

TEST(Scenario, GripperBallSizeAndContactReachTheProcessesAndBadOnesAreNamed) {
  auto argv = [](const std::string& keys) {
    return scenario_values("/tmp/juggler_gripper_scenario.yaml", keys,
                           "[juggler-planner, --gripper, '${gripper}', --ball-radius, '${ball_radius_m}', "
                           "--contact, '${contact}']");
  };
  EXPECT_EQ(argv(""), "wsg50 0.02 windows");  // the data sheet's gripper, squash balls
  EXPECT_EQ(argv("profile: seed\ngripper: ideal\nball_radius_m: 0.015\ncontact: instant\n"),
            "ideal 0.015 instant");
  struct Bad {
    const char* keys;
    const char* named;
  };
  for (const Bad& b :
       {Bad{"gripper: fastest\n", "unknown gripper profile 'fastest'"},
        Bad{"cell: torque_only\ngripper: seed\n", "gripper"}, Bad{"ball_radius_m: 0.2\n", "ball_radius_m"},
        Bad{"contact: sticky\n", "contact"}, Bad{"profile: fastest\n", "profile"}}) {
    try {
      argv(b.keys);
      ADD_FAILURE() << b.keys;
    } catch (const juggler::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(b.named), std::string::npos) << e.what();
    }
  }
}

TEST(Supervisor, KillWithoutRestartStaysDownAndTheRunGoesOn) {
  FaultSpec f;
  f.kind = "kill";
  f.at_s = 0.3;
  f.process = "controller";
  f.restart = false;
  auto ctl = sh("controller", "sleep 30", Restart::kOnFailure);  // the policy must not bring it back
  Supervisor s({sh("sim", "sleep 1.2; exit 0", Restart::kNever, true), ctl}, {f}, "");
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 0) << out.failed_process << " " << out.reason;
  ASSERT_EQ(out.faults.size(), 1u);
  EXPECT_TRUE(out.faults[0].fired);
  EXPECT_NEAR(out.faults[0].t_wall_s, 0.3, 0.15);
  EXPECT_GT(out.faults[0].epoch_us, 0);
  EXPECT_EQ(out.restarts.at("controller"), 0);
  ASSERT_GE(out.exits.size(), 2u);
  EXPECT_EQ(out.exits[0].process, "controller");
  EXPECT_TRUE(out.exits[0].by_fault);
  EXPECT_FALSE(out.exits[0].restarted);
  EXPECT_NE(out.exits[0].status.find("signal 9"), std::string::npos) << out.exits[0].status;
  EXPECT_EQ(out.alive_at_end, std::vector<std::string>{"sim"});
}

TEST(Supervisor, FaultsFireOnTheSimulatedClockAndStartDeferredProcesses) {
  const std::string marker = "/tmp/juggler_test_deferred_" + std::to_string(getpid());
  std::remove(marker.c_str());
  auto inject = sh("inject", "echo x > " + marker);
  inject.deferred = true;
  FaultSpec f;
  f.kind = "malformed";
  f.action = FaultSpec::Action::kStart;
  f.process = "inject";
  f.at_sim_s = 5.0;  // the clock below reaches 5 s after 0.5 s of wall time
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] {
    return 10.0 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  Supervisor s({sh("sim", "sleep 1.2; exit 0", Restart::kNever, true), inject}, {f}, "", clock);
  const auto out = s.run(10);
  EXPECT_EQ(out.exit_code, 0) << out.failed_process << " " << out.reason;
  ASSERT_EQ(out.faults.size(), 1u);
  EXPECT_TRUE(out.faults[0].fired);
  EXPECT_GE(out.faults[0].sim_s, 5.0);
  EXPECT_NEAR(out.faults[0].t_wall_s, 0.5, 0.2);
  std::ifstream in(marker);
  EXPECT_TRUE(in.good()) << "the deferred process never ran";
  bool clean_exit = false;
  for (const auto& e : out.exits) clean_exit = clean_exit || (e.process == "inject" && e.clean && !e.at_stop);
  EXPECT_TRUE(clean_exit);
  std::remove(marker.c_str());
}

TEST(Supervisor, SamplesTheResidentMemoryOfEveryInstance) {
  // The shell holds 40 MB in a variable from 0.5 s on (reading it takes a second or more on a loaded
  // machine). Sampled every 0.2 s for 4 s.
  const auto big = sh("big", "sleep 0.5; x=$(head -c 40000000 /dev/zero | tr '\\0' a); sleep 30");
  Supervisor s({sh("sim", "sleep 4.0; exit 0", Restart::kNever, true), big}, {}, "");
  const auto out = s.run(10, 0.2);
  EXPECT_EQ(out.exit_code, 0) << out.reason;
  const MemorySeries* m = nullptr;
  for (const auto& x : out.memory)
    if (x.process == "big") m = &x;
  ASSERT_NE(m, nullptr);
  ASSERT_GE(m->rss_mb.size(), 5u);
  EXPECT_EQ(m->instance, 1);
  EXPECT_GT(*std::max_element(m->rss_mb.begin(), m->rss_mb.end()) - m->rss_mb.front(), 35.0)
      << "the 40 MB allocation was not seen";
  EXPECT_LT(m->rss_mb.front(), 30.0);
  EXPECT_GT(read_vmrss_kb(getpid()), 0);
  EXPECT_EQ(read_vmrss_kb(-5), -1);
}

TEST(Scenario, FaultKindsBecomeArgumentsProcessesAndSignals) {
  std::ofstream("/tmp/juggler_fault_base.yaml")
      << "ball_source: truth\nprocesses:\n"
         "  - {name: sim, cmd: [juggler-sim, --lcm-url, '${lcm_url}'], ends_run: true}\n"
         "  - {name: planner, cmd: [juggler-planner], restart: on-failure}\n";
  std::ofstream("/tmp/juggler_fault_top.yaml")
      << "include: juggler_fault_base.yaml\nname: f\nfaults:\n"
         "  - {kind: packet_drops, fraction: 0.01}\n"
         "  - {kind: release_perturbed, sigma: 0.02}\n"
         "  - {kind: kill, process: planner, at_sim_s: 6}\n"
         "  - {kind: restart, process: planner, at_s: 2}\n"
         "  - {kind: malformed, at_sim_s: 4, seconds: 3, rate: 1000}\n";
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.70:7001?ttl=0", 1);
  const auto s = load_scenario("/tmp/juggler_fault_top.yaml");
  unsetenv("LCM_DEFAULT_URL");
  ASSERT_EQ(s.processes.size(), 3u);
  const std::vector<std::string> sim = {
      "juggler-sim",     "--lcm-url", "udpm://239.255.76.70:7001?ttl=0", "--drop-fraction", "0.01",
      "--release-sigma", "0.02"};
  EXPECT_EQ(s.processes[0].argv, sim);
  EXPECT_EQ(s.processes[2].name, "inject");
  EXPECT_TRUE(s.processes[2].deferred);
  EXPECT_EQ(s.processes[2].argv.at(0), "juggler-inject");
  ASSERT_EQ(s.faults.size(), 5u);
  EXPECT_EQ(s.faults[0].action, FaultSpec::Action::kNone);
  EXPECT_EQ(s.faults[0].params.at("fraction"), "0.01");
  EXPECT_EQ(s.faults[2].action, FaultSpec::Action::kSignal);
  EXPECT_EQ(s.faults[2].signal, SIGKILL);
  EXPECT_DOUBLE_EQ(s.faults[2].at_sim_s, 6);
  EXPECT_TRUE(s.faults[2].restart);
  EXPECT_EQ(s.faults[3].signal, SIGTERM);
  EXPECT_DOUBLE_EQ(s.faults[3].at_s, 2);
  EXPECT_LT(s.faults[3].at_sim_s, 0);
  EXPECT_EQ(s.faults[4].action, FaultSpec::Action::kStart);
  EXPECT_EQ(s.faults[4].process, "inject");

  auto fails_naming = [](const std::string& faults, const std::string& word) {
    std::ofstream("/tmp/juggler_fault_bad.yaml") << "include: juggler_fault_base.yaml\nname: f\nfaults:\n"
                                                 << faults;
    try {
      load_scenario("/tmp/juggler_fault_bad.yaml");
      ADD_FAILURE() << "accepted: " << faults;
    } catch (const juggler::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  fails_naming("  - {kind: meteor}\n", "unknown fault kind");
  fails_naming("  - {kind: ball_noise, scale: 2}\n", "ball_source: perception");
  fails_naming("  - {kind: kill, process: perception, at_s: 1}\n", "no process named 'perception'");
  fails_naming("  - {kind: kill, process: planner}\n", "at_s");
  fails_naming("  - {kind: packet_drops, fraction: 2}\n", "fraction");
  fails_naming("  - {kind: kill, process: planner, at_s: 1, restart: true, when: 3}\n", "when");
}
