#include "supervisor.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>

#include "scenario.hpp"

using namespace juggler::launch;

namespace {
ProcessSpec sh(const std::string& name, const std::string& script, Restart r = Restart::kNever, bool ends = false) {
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
  std::ofstream("/tmp/juggler_base.yaml") << "robot: iiwa14\nprocesses:\n  - {name: sim, cmd: [juggler-sim, --robot, "
                                             "'${robot}', --seed, '${seed}'], ends_run: true}\n"
                                             "  - {name: perception, cmd: [juggler-perception], when: {ball_source: perception}}\n";
  std::ofstream("/tmp/juggler_top.yaml") << "include: juggler_base.yaml\nname: top\nseed: 42\n";
  const auto s = load_scenario("/tmp/juggler_top.yaml");
  ASSERT_EQ(s.processes.size(), 1u);  // perception only with ball_source: perception
  EXPECT_EQ(s.processes[0].argv[2], "iiwa14");
  EXPECT_EQ(s.processes[0].argv[4], "42");
  EXPECT_TRUE(s.processes[0].ends_run);
}
