// Fault scenarios end to end: juggler-run on configs/scenarios/fault_*.yaml (the real simulator, controller,
// planner and, for injection, juggler-inject, supervised, on a private udpm LCM group per test) and
// summary.json's faults report: what was injected, what was observed, survived. Juggling quality is not
// asserted (the catch model is being reworked), only that the run survives the fault and goes on.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/common/subprocess.hpp"

namespace {

using nlohmann::json;

std::string private_url() {
  return "udpm://239.255.76.69:" + std::to_string(7700 + getpid() % 200) + "?ttl=0";
}

bool contains(const json& list, const std::string& s) {
  for (const auto& x : list)
    if (x == s) return true;
  return false;
}

// Runs a scenario to its end; returns summary.json (null when there is none; the run's output is in `log`).
json run_scenario(const std::string& scenario, int* rc, std::string* log) {
  const std::string out = std::string(JUGGLER_TEST_OUT) + "/" + scenario;
  *log = out + ".log";
  std::error_code ec;
  std::filesystem::create_directories(JUGGLER_TEST_OUT, ec);
  std::filesystem::remove_all(out, ec);
  *rc = juggler::proc::run({JUGGLER_RUN_BIN, scenario, "--no-plot", "--max-wall-s", "55", "--min-catches",
                            "0", "--lcm-url", private_url(), "--out", out},
                           {*log}, {}, true);
  std::ifstream in(out + "/summary.json");
  if (!in) return nullptr;
  json j;
  in >> j;
  return j;
}

// What every survived fault shows: a normal end, nothing crashed, no violation, the clock and the planner on.
void expect_went_on(const json& j, const json& f) {
  EXPECT_TRUE(j.at("faults").at("process_failure").is_null()) << j.at("faults").at("process_failure");
  for (const auto& [kind, n] : j.at("limit_violations").items()) EXPECT_EQ(n.get<long>(), 0) << kind;
  const double at = f.at("injected").at("sim_s").get<double>();
  const auto& after = f.at("observed").at("after");
  EXPECT_GT(after.at("sim_time_s").get<double>(), at + 1.0) << "the simulated clock stopped";
  EXPECT_GT(after.at("planner").at("status_time_s").get<double>(), at + 1.0)
      << "no PLANNER_STATUS after the fault";
  EXPECT_GT(f.at("observed").at("planner_statuses_after").get<long>(), 0);
  for (const auto& e : j.at("faults").at("exits")) {
    const bool crash_candidate = !e.at("by_fault").get<bool>() && !e.at("at_stop").get<bool>();
    EXPECT_TRUE(!crash_candidate || e.at("clean").get<bool>()) << e.dump();
  }
  EXPECT_TRUE(j.at("ok").get<bool>()) << "ok (with --min-catches 0) needs the fault survived";
}

}  // namespace

TEST(FaultScenarios, MalformedMessagesOnEveryChannelCrashNothingAndAreCounted) {
  int rc = 0;
  std::string log;
  const json j = run_scenario("fault_malformed", &rc, &log);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << log;
  const auto& list = j.at("faults").at("list");
  ASSERT_EQ(list.size(), 1u);
  const auto& f = list.at(0);
  EXPECT_EQ(f.at("kind"), "malformed");
  EXPECT_EQ(f.at("parameters").at("rate"), "2000");
  ASSERT_TRUE(f.at("injected").at("fired").get<bool>()) << f.dump(2);
  EXPECT_TRUE(f.at("survived").get<bool>()) << f.at("reason");
  expect_went_on(j, f);
  // Every process alive at the end, none restarted; the injector ran to its end.
  const auto& alive = j.at("faults").at("alive_at_end");
  for (const char* p : {"sim", "controller", "planner", "record"})
    EXPECT_TRUE(contains(alive, p)) << p << " " << alive;
  for (const auto& [p, n] : j.at("faults").at("restarts").items()) EXPECT_EQ(n.get<int>(), 0) << p;
  bool inject_clean = false;
  for (const auto& e : f.at("observed").at("exits"))
    inject_clean = inject_clean ||
                   (e.at("process") == "inject" && e.at("clean").get<bool>() && !e.at("at_stop").get<bool>());
  EXPECT_TRUE(inject_clean) << f.at("observed").at("exits");
  // The rejection counters rose.
  const auto& b = f.at("observed").at("before");
  const auto& a = f.at("observed").at("after");
  EXPECT_GT(a.at("sim").at("rejected_messages").get<long>(),
            b.at("sim").at("rejected_messages").get<long>() + 100);
  EXPECT_GT(a.at("controller").at("messages_rejected").get<long>(),
            b.at("controller").at("messages_rejected").get<long>() + 100);
  EXPECT_GT(a.at("controller").at("plans_rejected").get<long>(),
            b.at("controller").at("plans_rejected").get<long>());
  EXPECT_GT(a.at("planner").at("ball_states_rejected").get<long>(),
            b.at("planner").at("ball_states_rejected").get<long>());
  EXPECT_GT(j.at("log").at("malformed").get<long>(), 1000) << "the garbage was on the recorded bus";
  EXPECT_TRUE(j.at("faults").at("survived").get<bool>());
  EXPECT_EQ(rc, 0) << "see " << log;
}

TEST(FaultScenarios, PlannerKilledMidRunIsRestartedAndTheRunGoesOn) {
  int rc = 0;
  std::string log;
  const json j = run_scenario("fault_planner_kill", &rc, &log);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << log;
  const auto& f = j.at("faults").at("list").at(0);
  EXPECT_EQ(f.at("kind"), "kill");
  EXPECT_EQ(f.at("process"), "planner");
  ASSERT_TRUE(f.at("injected").at("fired").get<bool>()) << f.dump(2);
  EXPECT_EQ(f.at("injected").at("signal").get<int>(), 9);
  EXPECT_NEAR(f.at("injected").at("sim_s").get<double>(), 6.0, 0.2) << "scheduled at 6 s of simulated time";
  EXPECT_TRUE(f.at("survived").get<bool>()) << f.at("reason");
  expect_went_on(j, f);
  // The victim died by the signal and was started again; a new planner instance ran to the end.
  const auto& exits = f.at("observed").at("exits");
  ASSERT_GE(exits.size(), 1u);
  EXPECT_EQ(exits.at(0).at("status"), "killed by signal 9 (Killed)");
  EXPECT_TRUE(exits.at(0).at("by_fault").get<bool>());
  EXPECT_TRUE(exits.at(0).at("restarted").get<bool>());
  EXPECT_TRUE(contains(j.at("faults").at("alive_at_end"), "planner"));
  EXPECT_TRUE(j.at("memory").at("processes").contains("planner#2")) << "no second planner instance sampled";
  EXPECT_EQ(j.at("faults").at("restarts").at("planner").get<int>(), 0)
      << "a planned restart is not a failure";
  // The controller kept the arm while the planner was away.
  const auto& a = f.at("observed").at("after");
  EXPECT_FALSE(a.at("fri").at("brakes_engaged").get<bool>());
  EXPECT_EQ(a.at("controller").at("faults").get<long>(),
            f.at("observed").at("before").at("controller").at("faults").get<long>());
  EXPECT_TRUE(j.at("faults").at("survived").get<bool>());
  EXPECT_EQ(rc, 0) << "see " << log;
}

TEST(FaultScenarios, StalledControllerIsBrakedAndResumesWithoutTheBacklog) {
  int rc = 0;
  std::string log;
  const json j = run_scenario("fault_controller_stall", &rc, &log);
  ASSERT_FALSE(j.is_null()) << "no summary.json; see " << log;
  const auto& f = j.at("faults").at("list").at(0);
  EXPECT_EQ(f.at("kind"), "pause");
  EXPECT_EQ(f.at("process"), "controller");
  ASSERT_TRUE(f.at("injected").at("fired").get<bool>()) << f.dump(2);
  EXPECT_TRUE(f.at("survived").get<bool>()) << f.at("reason");
  expect_went_on(j, f);
  // Stopped, not killed: the same controller ran to the end.
  for (const auto& e : f.at("observed").at("exits")) EXPECT_TRUE(e.at("at_stop").get<bool>()) << e.dump();
  const auto& b = f.at("observed").at("before");
  const auto& a = f.at("observed").at("after");
  // The robot braked on the command timeout; the statuses that had queued up (hundreds in a 1 s stall) were
  // not acted on: the controller skipped them (its catch-up), and the robot ignored any late answer that got
  // through; it commands again at the end without a fault; the controller came back on the braked pose.
  EXPECT_GT(j.at("sim").at("brakes_events").get<long>(), 0);
  const long skipped = a.at("controller").at("backlog_statuses").get<long>() -
                       b.at("controller").at("backlog_statuses").get<long>();
  const long late = a.at("sim").at("commands_late").get<long>() - b.at("sim").at("commands_late").get<long>();
  EXPECT_GT(skipped + late, 100) << "skipped " << skipped << ", late " << late;
  EXPECT_FALSE(a.at("fri").at("brakes_engaged").get<bool>());
  EXPECT_EQ(a.at("fri").at("fault").get<int>(), 0) << a.at("fri").at("fault_detail");
  EXPECT_GT(a.at("controller").at("activations").get<long>(),
            b.at("controller").at("activations").get<long>());
  EXPECT_EQ(a.at("controller").at("faults").get<long>(), b.at("controller").at("faults").get<long>());
  EXPECT_GE(f.at("observed").at("catches_after").get<int>(), 5) << "juggling did not resume";
  EXPECT_TRUE(j.at("faults").at("survived").get<bool>());
  EXPECT_EQ(rc, 0) << "see " << log;
}
