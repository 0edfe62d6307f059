// juggler-run against hostile-but-fair use, with the real process graph (simulator, controller, planner,
// lcm-logger on udpm): text from a scenario or a flag never reaches a shell, a killed or hung-up run leaves
// no child behind, a run refuses a bus that is in use, and two runs started side by side with no URL each
// juggle on their own.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "daemon/common/subprocess.hpp"
#include "tests/tools/proc.hpp"  // tests/tools: child processes in their own group
#include "tools/launch/bus_guard.hpp"

namespace fs = std::filesystem;

namespace {

fs::path out_root() {
  fs::path p = fs::path(JUGGLER_TEST_OUT);
  fs::create_directories(p);
  return p;
}

//! The pids of "[launch] started NAME (pid N)" lines.
std::vector<pid_t> started_pids(const std::string& text) {
  std::vector<pid_t> pids;
  const std::regex re(R"(\[launch\] started \S+ \(pid ([0-9]+)\))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    pids.push_back(std::stoi((*it)[1]));
  return pids;
}

//! True while `pid` is a live process (a zombie awaiting its reaper counts as gone).
bool alive(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return false;
  const auto close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z';
}

//! Starts juggler-run on one_ball_max and waits until the planner (the last process) is up; returns its pids.
std::vector<pid_t> start_run(testproc::Proc* run, const fs::path& out, const std::string& log) {
  *run = testproc::spawn(
      {JUGGLER_RUN_BIN, "one_ball_max", "--seconds", "60", "--no-plot", "--out", out.string()}, log,
      log + ".err");
  std::vector<pid_t> pids;
  for (int i = 0; i < 200 && pids.size() < 5; ++i) {
    testproc::sleep_s(0.05);
    pids = started_pids(testproc::read_file(log));
  }
  return pids;
}

void expect_no_child_left(const std::vector<pid_t>& pids, double within_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(within_s);
  std::vector<pid_t> left;
  do {
    left.clear();
    for (pid_t p : pids)
      if (alive(p)) left.push_back(p);
    if (left.empty()) return;
    testproc::sleep_s(0.05);
  } while (std::chrono::steady_clock::now() < end);
  std::string list;
  for (pid_t p : left) {
    list += " " + std::to_string(p);
    kill(p, SIGKILL);
  }
  ADD_FAILURE() << "children still alive " << within_s << " s after the run died:" << list;
}

}  // namespace

TEST(RunSafety, ShellTextInAScenarioNameOrTheOutputFolderRunsNothing) {
  const fs::path root = out_root() / ("inject_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path marker1 = root / "PWNED_NAME", marker2 = root / "PWNED_OUT";
  const fs::path scen = root / "evil.yaml";
  std::ofstream(scen) << "include: " << JUGGLER_SOURCE_DIR << "/configs/scenarios/one_ball_max.yaml\n"
                      << "name: \"x'; touch " << marker1.string() << "; echo '\"\n";
  int rc = testproc::run({JUGGLER_RUN_BIN, scen.string(), "--seconds", "1", "--no-plot"}, 60,
                         (root / "name.log").string(), (root / "name.err").string());
  EXPECT_EQ(rc, 2);
  EXPECT_NE(testproc::read_file((root / "name.err").string()).find("may hold only letters"),
            std::string::npos)
      << testproc::read_file((root / "name.err").string());
  EXPECT_FALSE(fs::exists(marker1));

  // an output folder with a quote is a folder with a quote; the plot is made there too (no --no-plot)
  const fs::path out = root / ("out'; touch " + marker2.string() + "; echo '");
  rc = testproc::run(
      {JUGGLER_RUN_BIN, "one_ball_max", "--seconds", "2", "--min-catches", "0", "--out", out.string()}, 120,
      (root / "out.log").string(), (root / "out.err").string());
  EXPECT_EQ(rc, 0) << testproc::read_file((root / "out.log").string());
  EXPECT_FALSE(fs::exists(marker2));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "lcm_url"));
}

TEST(RunSafety, KillKillOfTheRunLeavesNoChildAliveAfterOneSecond) {
  const fs::path out = out_root() / "killed";
  fs::remove_all(out);
  testproc::Proc run;
  const std::string log = (out_root() / "killed.log").string();
  const auto pids = start_run(&run, out, log);
  ASSERT_EQ(pids.size(), 5u) << testproc::read_file(log);  // lcm-logger a bus, sim, controller, planner
  testproc::sleep_s(1.0);                                  // juggling under way
  kill(run.pid, SIGKILL);
  testproc::wait_for(run, 5);
  expect_no_child_left(pids, 1.0);
}

TEST(RunSafety, HangupStopsTheRunLikeCtrlC) {
  const fs::path out = out_root() / "hungup";
  fs::remove_all(out);
  testproc::Proc run;
  const std::string log = (out_root() / "hungup.log").string();
  const auto pids = start_run(&run, out, log);
  ASSERT_EQ(pids.size(), 5u) << testproc::read_file(log);
  testproc::sleep_s(1.0);
  kill(run.pid, SIGHUP);
  ASSERT_TRUE(testproc::wait_for(run, 30)) << "the run did not end on SIGHUP";
  expect_no_child_left(pids, 1.0);
  EXPECT_TRUE(fs::exists(out / "summary.json")) << testproc::read_file(log);  // summarised, as after Ctrl-C
}

TEST(RunSafety, ARunRefusesABusThatIsInUse) {
  const std::string url = juggler::launch::private_lcm_url(static_cast<unsigned>(getpid()) + 3);
  testproc::Proc talker = testproc::spawn(
      {JUGGLER_INJECT_BIN, "--lcm-url", url, "--seconds", "20", "--rate", "200"}, "/dev/null", "/dev/null");
  testproc::sleep_s(0.5);
  const std::string log = (out_root() / "busy.log").string();
  const int rc = testproc::run({JUGGLER_RUN_BIN, "one_ball_max", "--seconds", "2", "--no-plot", "--lcm-url",
                                url, "--out", (out_root() / "busy").string()},
                               60, log, log + ".err");
  testproc::signal_group(talker, SIGKILL);
  testproc::wait_for(talker, 5);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(testproc::read_file(log + ".err").find("is in use"), std::string::npos)
      << testproc::read_file(log + ".err");
}

TEST(RunSafety, TwoRunsSideBySideWithNoUrlEachJuggleOnTheirOwnBus) {
  unsetenv("LCM_DEFAULT_URL");
  testproc::Proc a, b;
  const fs::path oa = out_root() / "side_a", ob = out_root() / "side_b";
  fs::remove_all(oa);
  fs::remove_all(ob);
  const std::vector<std::string> args = {"one_ball_max", "--seconds",     "16",
                                         "--no-plot",    "--min-catches", "10"};
  auto with_out = [&](const fs::path& o) {
    std::vector<std::string> v = {JUGGLER_RUN_BIN};
    v.insert(v.end(), args.begin(), args.end());
    v.push_back("--out");
    v.push_back(o.string());
    return v;
  };
  a = testproc::spawn(with_out(oa), oa.string() + ".log", oa.string() + ".err");
  b = testproc::spawn(with_out(ob), ob.string() + ".log", ob.string() + ".err");
  ASSERT_TRUE(testproc::wait_for(a, 280));
  ASSERT_TRUE(testproc::wait_for(b, 280));
  nlohmann::json ja, jb;
  std::ifstream(oa / "summary.json") >> ja;
  std::ifstream(ob / "summary.json") >> jb;
  EXPECT_EQ(a.code, 0) << testproc::read_file(oa.string() + ".log");
  EXPECT_EQ(b.code, 0) << testproc::read_file(ob.string() + ".log");
  EXPECT_NE(ja.at("lcm_url"), jb.at("lcm_url"));
  EXPECT_GE(ja.at("max_consecutive_catches").get<int>(), 10) << ja.dump(2);
  EXPECT_GE(jb.at("max_consecutive_catches").get<int>(), 10) << jb.dump(2);
}

namespace {
bool sh(const std::vector<std::string>& argv) {
  return juggler::proc::run(argv, {"/dev/null"}, {"/dev/null"}) == 0;
}
}  // namespace

// The bus across a network link (configs/scenarios/two_hosts.yaml): simulator and controller here, the
// planner in the network namespace juggler_cell_b joined by a veth pair, the run's group routed over the
// link, ttl=1.
TEST(RunSafety, TwoHostsOverAVethLinkJuggle) {
  if (geteuid() != 0 || !sh({"ip", "-V"})) GTEST_SKIP() << "needs root and iproute2 (network namespaces)";
  const std::string group = "239.255.77.77";
  auto cleanup = [&] {
    sh({"ip", "route", "del", group + "/32", "dev", "jcell_a"});
    sh({"ip", "link", "del", "jcell_a"});
    sh({"ip", "netns", "del", "juggler_cell_b"});
  };
  cleanup();
  const auto in_b = [](std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"ip", "netns", "exec", "juggler_cell_b"});
    return argv;
  };
  if (!sh({"ip", "netns", "add", "juggler_cell_b"})) GTEST_SKIP() << "ip netns add is not permitted here";
  ASSERT_TRUE(sh({"ip", "link", "add", "jcell_a", "type", "veth", "peer", "name", "jcell_b"}));
  ASSERT_TRUE(sh({"ip", "link", "set", "jcell_b", "netns", "juggler_cell_b"}));
  ASSERT_TRUE(sh({"ip", "addr", "add", "10.213.7.1/24", "dev", "jcell_a"}));
  ASSERT_TRUE(sh({"ip", "link", "set", "jcell_a", "up"}));
  ASSERT_TRUE(sh(in_b({"ip", "addr", "add", "10.213.7.2/24", "dev", "jcell_b"})));
  ASSERT_TRUE(sh(in_b({"ip", "link", "set", "jcell_b", "up"})));
  ASSERT_TRUE(sh(in_b({"ip", "link", "set", "lo", "up"})));
  ASSERT_TRUE(
      sh({"ip", "route", "add", group + "/32", "dev", "jcell_a"}));  // only this group crosses the link
  ASSERT_TRUE(sh(in_b({"ip", "route", "add", "224.0.0.0/4", "dev", "jcell_b"})));
  const std::string url = "udpm://" + group + ":" + std::to_string(24000 + getpid() % 1000) + "?ttl=1";
  const fs::path out = out_root() / "two_hosts";
  fs::remove_all(out);
  const std::string log = out.string() + ".log";
  const int rc = testproc::run({JUGGLER_RUN_BIN, "two_hosts", "--seconds", "56", "--no-plot", "--min-catches",
                                "50", "--lcm-url", url, "--out", out.string()},
                               280, log, log + ".err");
  cleanup();
  nlohmann::json j;
  std::ifstream(out / "summary.json") >> j;
  EXPECT_EQ(rc, 0) << testproc::read_file(log);
  EXPECT_GE(j.at("max_consecutive_catches").get<int>(), 50) << j.dump(2);
  EXPECT_EQ(j.at("lcm_url"), url);
}
