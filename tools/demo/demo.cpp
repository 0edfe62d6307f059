// juggler-demo (tools/juggler demo): until the arm can juggle, the main job is this: start juggler-sim,
// hold the latched pose in FRI torque mode with a zero overlay (gravity compensation alone holds the arm),
// drop a ball into the open gripper, close it, and report what happened. Exit 0 when the ball is held.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <juggler/ball_truth_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_command_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/common/subprocess.hpp"

namespace {

const char* event_name(int8_t t) {
  static const char* names[] = {"LAUNCH",        "CATCH", "RELEASE", "DROP",    "BALL_CONTACT",
                                "ARM_COLLISION", "FAULT", "BRAKES",  "SESSION", "RESET"};
  return t >= 0 && t < 10 ? names[t] : "?";
}

//! The demo's controller: answers every status, drives the script by sim time.
struct Demo {
  lcm::LCM* lcm = nullptr;
  juggler::RobotKinematics* kin = nullptr;
  double drop_height_m = 0.15;
  std::vector<double> q0;
  int64_t active_at = -1, dropped_at = -1, closed_at = -1, last_utime = 0;
  double max_error_rad = 0;
  bool active = false;
  std::vector<juggler::sim_event_t> events;
  juggler::ball_truth_t truth{};
  juggler::schunk_wsg_status_t wsg{};
  juggler::iiwa_status_t status{};
  juggler::iiwa_command_t cmd{};

  void on_status(const lcm::ReceiveBuffer*, const std::string&, const juggler::iiwa_status_t* s) {
    if (q0.empty()) q0 = s->joint_position_measured;  // the latched pose
    status = *s;
    last_utime = s->utime;
    if (active) {
      if (active_at < 0) active_at = s->utime;
      for (int i = 0; i < 7; ++i)
        max_error_rad = std::max(max_error_rad, std::abs(s->joint_position_measured[i] - q0[i]));
    }
    if (active_at >= 0 && dropped_at < 0 && s->utime >= active_at + 100000) drop_ball(*s);
    if (dropped_at >= 0 && closed_at < 0 && s->utime >= dropped_at + 700000) close_gripper(s->utime);
    cmd.utime = s->utime;
    cmd.num_joints = 7;
    cmd.joint_position = q0;
    cmd.num_torques = 7;
    cmd.joint_torque.assign(7, 0.0);
    lcm->publish("IIWA_COMMAND", &cmd);
  }
  void drop_ball(const juggler::iiwa_status_t& s) {
    juggler::JointVector q;
    for (int i = 0; i < 7; ++i) q(i) = s.joint_position_measured[i];
    const Eigen::Vector3d p = kin->grasp_pose(q).translation() + Eigen::Vector3d(0, 0, drop_height_m);
    juggler::sim_control_t c{};
    c.utime = s.utime;
    c.type = juggler::sim_control_t::TYPE_LAUNCH;
    c.ball_id = 0;
    for (int k = 0; k < 3; ++k) c.position[k] = p(k);
    lcm->publish("SIM_CONTROL", &c);
    dropped_at = s.utime;
    std::printf("t = %6.3f s  drop a ball from %.0f mm above the grasp point\n", s.utime * 1e-6,
                1e3 * drop_height_m);
  }
  void close_gripper(int64_t utime) {
    juggler::schunk_wsg_command_t w{};
    w.utime = utime;
    w.target_position_mm = 0;
    w.force = 40;
    lcm->publish("SCHUNK_WSG_COMMAND", &w);
    closed_at = utime;
    std::printf("t = %6.3f s  close the gripper (target 0 mm, 40 N)\n", utime * 1e-6);
  }
  void on_fri(const lcm::ReceiveBuffer*, const std::string&, const juggler::fri_state_t* f) {
    active = f->session_state == juggler::fri_state_t::SESSION_COMMANDING_ACTIVE;
  }
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const juggler::sim_event_t* e) {
    events.push_back(*e);
    std::printf("t = %6.3f s  event %-13s ball %2d  %s\n", e->utime * 1e-6, event_name(e->type), e->ball_id,
                e->detail.c_str());
  }
  void on_truth(const lcm::ReceiveBuffer*, const std::string&, const juggler::ball_truth_t* t) { truth = *t; }
  void on_wsg(const lcm::ReceiveBuffer*, const std::string&, const juggler::schunk_wsg_status_t* w) {
    wsg = *w;
  }
};

std::string sibling(const std::string& name) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  std::string self = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("./juggler-demo");
  return self.substr(0, self.find_last_of('/') + 1) + name;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-demo: the simulator holds the arm under gravity; a ball is dropped into the gripper"};
  bool realtime = false;
  std::string url, robot = "iiwa7";
  double seconds = 2.5;
  app.add_flag("--realtime", realtime, "run the simulator against the wall clock (default: lockstep)");
  app.add_option("--lcm-url", url, "LCM URL (default: LCM's udpm default)");
  app.add_option("--robot", robot, "iiwa7 | iiwa14");
  app.add_option("--seconds", seconds, "sim seconds to run");
  CLI11_PARSE(app, argc, argv);

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "juggler-demo: LCM is not available (ip route add 224.0.0.0/4 dev lo)\n");
    return 3;
  }
  const juggler::RobotDescription desc = juggler::load_robot(robot);
  juggler::RobotKinematics kin(desc);
  Demo demo;
  demo.lcm = &lcm;
  demo.kin = &kin;
  lcm.subscribe("IIWA_STATUS", &Demo::on_status, &demo);
  lcm.subscribe("IIWA_FRI_STATE", &Demo::on_fri, &demo);
  lcm.subscribe("SIM_EVENT", &Demo::on_event, &demo);
  lcm.subscribe("BALL_TRUTH", &Demo::on_truth, &demo);
  lcm.subscribe("SCHUNK_WSG_STATUS", &Demo::on_wsg, &demo);

  const std::string sim = sibling("juggler-sim");
  std::vector<std::string> args = {
      sim, realtime ? "--realtime" : "--lockstep", "--robot", robot, "--duration", std::to_string(seconds)};
  if (!url.empty()) args.insert(args.end(), {"--lcm-url", url});
  std::printf("juggler-demo: %s, %s, arm held in FRI torque mode with a zero overlay\n", desc.model.c_str(),
              realtime ? "real time" : "lockstep");
  const int pid = juggler::proc::start(args);
  int status = -1;  // the simulator's exit status, -1 while it runs
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < give_up && status < 0) {
    lcm.handleTimeout(10);
    status = juggler::proc::poll(pid);
  }
  if (status < 0) status = juggler::proc::stop(pid);
  while (lcm.handleTimeout(50) > 0) {
  }

  // What happened.
  bool caught = false, dropped = false;
  for (const auto& e : demo.events) {
    caught |= e.type == juggler::sim_event_t::TYPE_CATCH;
    dropped |= e.type == juggler::sim_event_t::TYPE_DROP || e.type == juggler::sim_event_t::TYPE_FAULT;
  }
  if (demo.status.num_joints != 7 || demo.truth.num_balls < 1) {
    std::printf("juggler-demo: FAILED: no status from juggler-sim (exit status %d)\n", status);
    return 1;
  }
  juggler::JointVector q;
  for (int i = 0; i < 7; ++i) q(i) = demo.status.joint_position_measured[i];
  const Eigen::Vector3d gp = kin.grasp_pose(q).translation();
  const Eigen::Vector3d b(demo.truth.position[0][0], demo.truth.position[0][1], demo.truth.position[0][2]);
  const Eigen::Vector3d rel = b - gp;
  const bool held = demo.truth.phase[0] == juggler::ball_truth_t::PHASE_HELD;
  std::printf("\nafter %.3f s of sim time:\n", demo.last_utime * 1e-6);
  std::printf("  ball 0: %s, %.1f mm from the grasp point (x %.1f, y %.1f, z %.1f mm)\n",
              held ? "HELD" : "NOT held", 1e3 * rel.norm(), 1e3 * rel.x(), 1e3 * rel.y(), 1e3 * rel.z());
  std::printf("  gripper: opening %.1f mm, force %.1f N\n", demo.wsg.actual_position_mm,
              demo.wsg.actual_force);
  std::printf("  arm: max tracking error %.2e rad over %.3f s of COMMANDING_ACTIVE\n", demo.max_error_rad,
              demo.active_at >= 0 ? (demo.last_utime - demo.active_at) * 1e-6 : 0.0);
  const bool ok = caught && held && !dropped && rel.norm() < 0.015 && demo.max_error_rad < 1e-3;
  std::printf("juggler-demo: %s\n",
              ok ? "OK: the arm held its pose and the gripper holds the ball" : "FAILED");
  return ok ? 0 : 1;
}
