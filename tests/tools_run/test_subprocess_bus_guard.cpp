// Unit tests of the pieces that keep runs safe and apart: child processes from an argv (no shell), the
// free-port check and the private URL, and the busy-bus refusal (memq-free: real udpm sockets on loopback).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <thread>

#include "daemon/common/subprocess.hpp"
#include "tools/launch/bus_guard.hpp"

namespace fs = std::filesystem;
using namespace juggler;

TEST(Subprocess, ArgumentsReachTheProgramLiterallyNeverThroughAShell) {
  const fs::path marker = fs::temp_directory_path() / ("juggler_pwned_" + std::to_string(getpid()));
  fs::remove(marker);
  int rc = -1;
  const std::string evil = "x'; touch " + marker.string() + "; echo '";
  const std::string out = proc::capture({"printf", "%s", evil}, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out, evil);
  EXPECT_FALSE(fs::exists(marker));
}

TEST(Subprocess, ExitStatusSignalAndMissingProgram) {
  EXPECT_EQ(proc::run({"sh", "-c", "exit 7"}), 7);
  EXPECT_EQ(proc::run({"sh", "-c", "kill -TERM $$"}), 128 + SIGTERM);
  EXPECT_EQ(proc::run({"/nonexistent/juggler-no-such-program"}), 127);
  EXPECT_EQ(proc::run({}), 127);
}

TEST(Subprocess, RedirectsWriteAndAppendFiles) {
  const fs::path f = fs::temp_directory_path() / ("juggler_redirect_" + std::to_string(getpid()));
  ASSERT_EQ(proc::run({"sh", "-c", "echo one; echo two >&2"}, {f.string()}, {}, true), 0);
  ASSERT_EQ(proc::run({"echo", "three"}, {f.string(), true}), 0);
  std::ifstream in(f);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all, "one\ntwo\nthree\n");
  fs::remove(f);
}

TEST(Subprocess, AStartedChildIsPolledAndStoppedTermThenKill) {
  using juggler::proc::poll;
  using juggler::proc::start;
  using juggler::proc::stop;
  const int quick = start({"/bin/sh", "-c", "exit 3"});
  ASSERT_GT(quick, 0);
  int st = -1;
  for (int i = 0; i < 500 && st < 0; ++i, usleep(10'000)) st = poll(quick);
  EXPECT_EQ(st, 3);
  const int sleeper = start({"/bin/sleep", "30"});
  EXPECT_EQ(poll(sleeper), -1) << "still running";
  EXPECT_EQ(stop(sleeper), 128 + SIGTERM);
  // a child that ignores SIGTERM is killed after the grace time
  const int stubborn = start({"/bin/sh", "-c", "trap '' TERM; exec sleep 30"});
  usleep(200'000);  // the trap is set
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(stop(stubborn, 0.3), 128 + SIGKILL);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  // a program that cannot be executed exits 127
  const int missing = start({"/nonexistent/program"});
  st = -1;
  for (int i = 0; i < 500 && st < 0; ++i, usleep(10'000)) st = poll(missing);
  EXPECT_EQ(st, 127);
}

TEST(BusGuard, APortAnLcmProcessListensOnIsNotFree) {
  const std::string url = launch::private_lcm_url(static_cast<unsigned>(getpid()));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(url, m, std::regex(R"(^udpm://239\.255\.76\.67:([0-9]+)\?ttl=0$)"))) << url;
  const int port = std::stoi(m[1]);
  EXPECT_GE(port, 20000);
  EXPECT_LT(port, 32000);
  EXPECT_TRUE(launch::udp_port_free(port));
  lcm::LCM listener(url);
  ASSERT_TRUE(listener.good());
  struct Sink {
    void on(const lcm::ReceiveBuffer*, const std::string&) {}
  } sink;
  listener.subscribe("ANY", &Sink::on, &sink);  // udpm binds its port with the first subscription
  EXPECT_FALSE(launch::udp_port_free(port));
  // and a new private URL avoids it
  EXPECT_NE(launch::private_lcm_url(static_cast<unsigned>(getpid())), url);
}

TEST(BusGuard, ExplicitThenEnvironmentThenPrivate) {
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(launch::choose_lcm_url("udpm://239.255.76.67:23456?ttl=0"), "udpm://239.255.76.67:23456?ttl=0");
  EXPECT_STREQ(std::getenv("LCM_DEFAULT_URL"), "udpm://239.255.76.67:23456?ttl=0");
  EXPECT_EQ(launch::choose_lcm_url(""),
            "udpm://239.255.76.67:23456?ttl=0");  // inherited from the environment
  unsetenv("LCM_DEFAULT_URL");
  const std::string a = launch::choose_lcm_url("");
  EXPECT_NE(a.find("udpm://239.255.76.67:"), std::string::npos);
  EXPECT_STREQ(std::getenv("LCM_DEFAULT_URL"), a.c_str());
  unsetenv("LCM_DEFAULT_URL");
}

TEST(BusGuard, ABusWithTrafficIsRefusedAndNamed) {
  const std::string url = launch::private_lcm_url(static_cast<unsigned>(getpid()) + 17);
  EXPECT_NO_THROW(launch::require_quiet_bus(url, 0.2));
  std::atomic<bool> stop{false};
  std::thread talker([&] {
    lcm::LCM lcm(url);
    const uint8_t byte = 0;
    while (!stop) {
      lcm.publish("IIWA_STATUS", &byte, 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  try {
    launch::require_quiet_bus(url, 0.3);
    ADD_FAILURE() << "a busy bus was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("IIWA_STATUS"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
  }
  stop = true;
  talker.join();
}

TEST(BusGuard, LabChannelsAreTheSimulationsOwn) {
  for (const char* c :
       {"SIM_STATUS", "SIM_EVENT", "SIM_CONTROL", "BALL_TRUTH", "IIWA_FRI_STATE", "LOCKSTEP_ACK"})
    EXPECT_TRUE(juggler::launch::is_lab_channel(c)) << c;
  for (const char* c :
       {"IIWA_STATUS", "IIWA_COMMAND", "IIWA_STATUS_TELEMETRY", "SCHUNK_WSG_STATUS", "SCHUNK_WSG_COMMAND",
        "PLAN", "CONTROLLER_STATUS", "PLANNER_STATUS", "BALL_STATE", "BALL_FEED_REQUEST", "CAMERA_LEFT"})
    EXPECT_FALSE(juggler::launch::is_lab_channel(c)) << c;
}
