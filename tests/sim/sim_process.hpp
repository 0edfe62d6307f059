// Integration-test helpers: juggler-sim as a real child process on a private udpm LCM port.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <juggler/ball_truth_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <thread>
#include <vector>

namespace juggler::sim::test {

//! A udpm URL on a port of its own, so that tests running side by side do not hear each other.
inline std::string private_lcm_url(int salt = 0) {
  const int port = 20000 + (static_cast<int>(getpid()) * 7 + salt * 131) % 20000;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

//! juggler-sim started with fork/exec; killed (SIGTERM, then SIGKILL) on destruction.
class SimProcess {
 public:
  //! Starts juggler-sim with `args`; its stderr goes to `stderr_path` when given.
  explicit SimProcess(const std::vector<std::string>& args, const std::string& stderr_path = "") {
    std::vector<char*> argv;
    std::string exe = JUGGLER_SIM_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
      if (!stderr_path.empty()) {
        FILE* f = std::fopen(stderr_path.c_str(), "w");
        if (f) dup2(fileno(f), 2);
      }
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
  }
  ~SimProcess() { stop(); }
  //! True while the child runs.
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      status_ = st;
      pid_ = -1;
      return false;
    }
    return true;
  }
  //! SIGTERM and reap; returns the exit code.
  int stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      for (int i = 0; i < 200 && running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (pid_ > 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status_, 0);
        pid_ = -1;
      }
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  //! Waits for the child to exit by itself; returns its exit code or -1 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (running()) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
};

//! Writes configs/sim.yaml with edits applied to a temporary file; returns its path.
inline std::string temp_config(const std::function<void(YAML::Node&)>& edit, const std::string& tag) {
  YAML::Node n = YAML::LoadFile(std::string(JUGGLER_SOURCE_DIR) + "/configs/sim.yaml");
  edit(n);
  std::string path = "/tmp/juggler_sim_test_" + std::to_string(getpid()) + "_" + tag + ".yaml";
  YAML::Emitter out;
  out << n;
  std::ofstream(path) << out.c_str();
  return path;
}

//! Everything juggler-sim publishes, as received by a test.
struct Bus {
  explicit Bus(const std::string& url) : lcm(url) {
    lcm.subscribe("IIWA_STATUS", &Bus::on_status, this);
    lcm.subscribe("IIWA_FRI_STATE", &Bus::on_fri, this);
    lcm.subscribe("SIM_EVENT", &Bus::on_event, this);
    lcm.subscribe("SIM_STATUS", &Bus::on_sim_status, this);
    lcm.subscribe("BALL_TRUTH", &Bus::on_truth, this);
    lcm.subscribe("SCHUNK_WSG_STATUS", &Bus::on_wsg, this);
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const iiwa_status_t* m) {
    statuses.push_back(*m);
    status_wall.push_back(std::chrono::steady_clock::now());
    if (responder) responder(*m);
  }
  void on_fri(const lcm::ReceiveBuffer*, const std::string&, const fri_state_t* m) { fri.push_back(*m); }
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const sim_event_t* m) { events.push_back(*m); }
  void on_sim_status(const lcm::ReceiveBuffer*, const std::string&, const sim_status_t* m) {
    sim_status.push_back(*m);
  }
  void on_truth(const lcm::ReceiveBuffer*, const std::string&, const ball_truth_t* m) {
    truth = *m;
    ++truths;
  }
  void on_wsg(const lcm::ReceiveBuffer*, const std::string&, const schunk_wsg_status_t* m) { wsg = *m; }

  //! Handles messages for up to `seconds` or until `done()`; returns done().
  bool spin(
      double seconds, const std::function<bool()>& done = [] { return false; }) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (done()) return true;
      lcm.handleTimeout(5);
    }
    return done();
  }
  int count_events(int8_t type) const {
    int n = 0;
    for (const auto& e : events) n += e.type == type;
    return n;
  }
  //! Publishes a hold / overlay command for status `s` (torque mode).
  void command(const iiwa_status_t& s, const std::vector<double>& q, const std::vector<double>& tau) {
    iiwa_command_t c;
    c.utime = s.utime;
    c.num_joints = 7;
    c.joint_position = q;
    c.num_torques = 7;
    c.joint_torque = tau;
    lcm.publish("IIWA_COMMAND", &c);
  }

  lcm::LCM lcm;
  std::function<void(const iiwa_status_t&)> responder;
  std::vector<iiwa_status_t> statuses;
  std::vector<std::chrono::steady_clock::time_point> status_wall;
  std::vector<fri_state_t> fri;
  std::vector<sim_event_t> events;
  std::vector<sim_status_t> sim_status;
  ball_truth_t truth;
  int truths = 0;
  schunk_wsg_status_t wsg{};
};

}  // namespace juggler::sim::test
