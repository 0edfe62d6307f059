// juggler-perception as a process over real udpm LCM: bad input, a camera that stops, a thrown ball
// tracked; and (when juggler-sim is given) the simulator's cameras end to end against BALL_TRUTH.
#include <gtest/gtest.h>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <thread>

#include "ballistic_run.hpp"
#include "camera_rig.hpp"
#include "image_translate.hpp"
#include "test_scene.hpp"

using namespace juggler;

namespace {

std::string g_perception_bin, g_sim_bin;
const std::string kUrl = "udpm://239.255.76.67:7711?ttl=0&recv_buf_size=4194304";  // private port: other tests use the default

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int stop(pid_t pid) {
  kill(pid, SIGTERM);
  int status = 0;
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -2;
}

bool alive(pid_t pid) { return waitpid(pid, nullptr, WNOHANG) == 0; }

struct Listener {
  std::vector<ball_state_t> states;
  std::vector<perception_status_t> status;
  std::map<std::int64_t, ball_truth_t> truth;
  void on_state(const lcm::ReceiveBuffer*, const std::string&, const ball_state_t* m) { states.push_back(*m); }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const perception_status_t* m) { status.push_back(*m); }
  void on_truth(const lcm::ReceiveBuffer*, const std::string&, const ball_truth_t* m) { truth[m->utime] = *m; }
};

void pump(lcm::LCM& lcm, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) lcm.handleTimeout(5);
}

}  // namespace

TEST(PerceptionProcess, CarriesOnThroughBadInputAndAStoppedCamera) {
  lcm::LCM lcm(kUrl);
  ASSERT_TRUE(lcm.good());
  Listener l;
  lcm.subscribe("BALL_STATE", &Listener::on_state, &l);
  lcm.subscribe("PERCEPTION_STATUS", &Listener::on_status, &l);
  const pid_t pid = spawn({g_perception_bin, "--lcm-url", kUrl, "--robot", "none", "--status-hz", "20"});
  pump(lcm, 0.7);  // start-up
  ASSERT_TRUE(alive(pid));

  const ConfigNode root = ConfigNode::load_file(config_dir() + "/perception.yaml");
  auto rig_cfg = sim::load_camera_rig_config(root["cameras"]);
  rig_cfg.noise.enabled = false;
  mjModel* m = sim::load_model_from_string(sim::test_scene_xml(rig_cfg.cameras));
  mjData* d = mj_makeData(m);
  const auto flights = perception::crossing_volleys(1, 1, 5);
  const auto& f = flights[0][0];
  std::int64_t last_utime = 0;
  {
    sim::CameraRig rig(m, rig_cfg);
    std::vector<sim::CameraImages> imgs;
    for (int k = 0; k < 40; ++k) {
      const double t = f.t0_s + k / 60.0;
      last_utime = std::llround(t * 1e6);
      sim::set_ball_state(m, d, 0, f.at(t));
      sim::set_ball_state(m, d, 1, {0, 0, -5});
      sim::set_ball_state(m, d, 2, {0.1, 0, -5});
      mj_forward(m, d);
      rig.render(d, last_utime, imgs);
      for (int c = 0; c < 3; ++c) {
        if (c == 2 && k >= 20) continue;  // camera 'right' stops half way
        const auto msg = sim::to_image_array(imgs[c], k);
        lcm.publish(sim::camera_channel(imgs[c].name), &msg);
      }
      if (k % 5 == 1) {  // bad input: empty array, garbage bytes, wrong size
        image_array_t empty;
        empty.header.utime = last_utime;
        empty.header.frame_name = "front";
        empty.num_images = 0;
        lcm.publish("CAMERA_front", &empty);
        const char garbage[64] = {1, 2, 3};
        lcm.publish("CAMERA_left", garbage, sizeof(garbage));
        auto small = sim::to_image_array(imgs[0], k);
        small.images[0].width = 100;
        lcm.publish("CAMERA_front", &small);
      }
      pump(lcm, 0.01);
    }
  }
  pump(lcm, 0.4);  // 'right' is silent for 20 frames (333 ms of frame time) > camera_timeout_s
  ASSERT_TRUE(alive(pid)) << "juggler-perception died on bad input";
  ASSERT_FALSE(l.status.empty());
  const auto& st = l.status.back();
  ASSERT_EQ(st.num_cameras, 3);
  EXPECT_TRUE(st.camera_ok[0]);
  EXPECT_TRUE(st.camera_ok[1]);
  EXPECT_FALSE(st.camera_ok[2]) << "camera 'right' stopped 20 frames ago";
  EXPECT_NE(st.last_message.find("right"), std::string::npos) << st.last_message;
  EXPECT_GE(st.frames_rejected, 8);  // 24 bad messages sent; udpm may drop some of the bursts
  EXPECT_EQ(st.num_tracks, 1);
  EXPECT_GT(st.latency_ms_p50, 0.0);
  // The ball was tracked, also on two cameras.
  ASSERT_FALSE(l.states.empty());
  const auto& bs = l.states.back();
  EXPECT_EQ(bs.source, "perception");
  ASSERT_EQ(bs.num_balls, 1);
  EXPECT_EQ(bs.utime, last_utime);  // the last (two-camera) set is processed, complete or flushed
  const Eigen::Vector3d truth = f.at(bs.utime * 1e-6);
  const Eigen::Vector3d est(bs.position[0][0], bs.position[0][1], bs.position[0][2]);
  EXPECT_LT((est - truth).norm(), 0.003);
  EXPECT_GT(bs.quality[0], 0.5);
  EXPECT_GT(bs.covariance[0][0], 0.0);
  EXPECT_EQ(stop(pid), 0);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(PerceptionProcess, SimulatorCamerasEndToEnd) {
  if (g_sim_bin.empty() || access(g_sim_bin.c_str(), X_OK) != 0) GTEST_SKIP() << "juggler-sim not built";
  lcm::LCM lcm(kUrl);
  ASSERT_TRUE(lcm.good());
  Listener l;
  lcm.subscribe("BALL_STATE", &Listener::on_state, &l);
  lcm.subscribe("BALL_TRUTH", &Listener::on_truth, &l);
  const pid_t perc = spawn({g_perception_bin, "--lcm-url", kUrl, "--robot", "iiwa7", "--lockstep-participant",
                            "perception"});
  pump(lcm, 0.5);
  // Lockstep with perception as a participant: every frame set is processed before the sim steps on.
  const pid_t sim = spawn({g_sim_bin, "--cameras", "--lockstep", "--participants", "perception", "--duration", "1.6",
                           "--lcm-url", kUrl});
  pump(lcm, 0.5);
  sim_control_t launch{};
  launch.utime = 300000;  // applied at 0.3 s of sim time: the same run every time
  launch.type = sim_control_t::TYPE_LAUNCH;
  launch.ball_id = 0;
  const double p0[3] = {0.45, 0.45, 0.8}, v0[3] = {0.0, -0.6, 3.6};
  for (int k = 0; k < 3; ++k) {
    launch.position[k] = p0[k];
    launch.velocity[k] = v0[k];
  }
  lcm.publish("SIM_CONTROL", &launch);
  for (int i = 0; i < 200 && alive(sim); ++i) pump(lcm, 0.05);
  pump(lcm, 0.3);
  stop(sim);
  EXPECT_EQ(stop(perc), 0);
  // Compare every ball estimate in flight with the truth at the same utime.
  int scored = 0;
  double sq = 0, worst = 0;
  for (const auto& s : l.states) {
    auto it = l.truth.find(s.utime);
    if (it == l.truth.end()) continue;
    const auto& t = it->second;
    for (int b = 0; b < t.num_balls; ++b) {
      if (t.phase[b] != ball_truth_t::PHASE_FLIGHT) continue;
      const Eigen::Vector3d p(t.position[b][0], t.position[b][1], t.position[b][2]);
      double best = 1;
      for (int i = 0; i < s.num_balls; ++i)
        best = std::min(best, (Eigen::Vector3d(s.position[i][0], s.position[i][1], s.position[i][2]) - p).norm());
      if (best > 0.05) continue;  // not (yet) seen
      ++scored;
      sq += best * best;
      worst = std::max(worst, best);
    }
  }
  std::printf("end to end: %d ball estimates scored against BALL_TRUTH, rms %.2f mm, max %.2f mm (%zu states)\n",
              scored, scored ? 1e3 * std::sqrt(sq / scored) : 0.0, 1e3 * worst, l.states.size());
  EXPECT_GT(scored, 20);
  EXPECT_GE(l.states.size(), 95u);  // 1.6 s at 60 Hz: one BALL_STATE per frame set, none lost
  if (scored) {
    EXPECT_LT(std::sqrt(sq / scored), 0.005);
  }
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) g_perception_bin = argv[1];
  if (argc > 2) g_sim_bin = argv[2];
  return RUN_ALL_TESTS();
}
