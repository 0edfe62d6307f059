// juggler-perception as a process over real udpm LCM: bad input, a camera that stops, a thrown ball
// tracked; and (when juggler-sim is built) the closed loop: the simulator's cameras in lockstep, a ball
// thrown through the view and one held in the gripper, every frame set scored against BALL_TRUTH at its
// utime.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/schunk_wsg_command_t.hpp>
#include <juggler/sim_control_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/common/subprocess.hpp"
#include "daemon/perception/translate.hpp"
#include "sim/cameras/camera_rig.hpp"
#include "sim/cameras/image_translate.hpp"
#include "sim/cameras/test_scene.hpp"
#include "tests/sim/sim_process.hpp"
#include "tools/perception_bench/ballistic_run.hpp"
#include "tools/run/perception_score.hpp"

using namespace juggler;

namespace {

std::string g_perception_bin, g_sim_bin;
const std::string kUrl = sim::test::private_lcm_url() + "&recv_buf_size=4194304";

pid_t spawn(const std::vector<std::string>& args) { return juggler::proc::start(args); }

// 0 when it exited cleanly on SIGTERM
int stop(pid_t pid) { return juggler::proc::stop(pid, 5.0); }

bool alive(pid_t pid) { return juggler::proc::poll(pid) < 0; }

struct Listener {
  std::vector<ball_state_t> states;
  std::vector<perception_status_t> status;
  std::map<std::int64_t, ball_truth_t> truth;
  void on_state(const lcm::ReceiveBuffer*, const std::string&, const ball_state_t* m) {
    states.push_back(*m);
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const perception_status_t* m) {
    status.push_back(*m);
  }
  void on_truth(const lcm::ReceiveBuffer*, const std::string&, const ball_truth_t* m) {
    truth[m->utime] = *m;
  }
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

// ---- Closed loop: juggler-sim --cameras --lockstep with juggler-perception as a lockstep participant ----

//! Everything the closed-loop run publishes that the scoring needs; ball pixels of each camera frame from the
//! label images (to know when a ball is visible). A thread of its own only receives (copies the messages into
//! a queue, answers IIWA_STATUS through on_status): 27 MB/s of images must not overflow the socket while the
//! test decodes them on a loaded machine.
struct ClosedLoopBus {
  struct Raw {
    std::string channel;
    std::int64_t recv_us;
    std::vector<std::uint8_t> data;
  };

  explicit ClosedLoopBus(const std::string& url)
      : lcm(url),
        cams(perception::load_camera_models(
            ConfigNode::load_file(config_dir() + "/perception.yaml")["cameras"])),
        scorer(cams) {
    for (const char* ch : {"CAMERA_.*", "BALL_STATE", "BALL_TRUTH", "PERCEPTION_STATUS"})
      lcm.subscribe(ch, &ClosedLoopBus::on_message, this);
    lcm.subscribe("IIWA_STATUS", &ClosedLoopBus::on_iiwa, this);
    rx = std::thread([this] {
      while (!stop_rx) lcm.handleTimeout(5);
    });
  }
  ~ClosedLoopBus() { stop_receiving(); }
  void stop_receiving() {
    stop_rx = true;
    if (rx.joinable()) rx.join();
  }
  // Receiving thread.
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    const auto* d = static_cast<const std::uint8_t*>(rb->data);
    std::lock_guard<std::mutex> l(mu);
    queue.push_back(Raw{channel, rb->recv_utime, std::vector<std::uint8_t>(d, d + rb->data_size)});
  }
  void on_iiwa(const lcm::ReceiveBuffer*, const std::string&, const iiwa_status_t* m) {
    if (on_status) on_status(*m);
  }
  // Test thread: decodes and scores what came.
  void drain() {
    std::deque<Raw> batch;
    {
      std::lock_guard<std::mutex> l(mu);
      batch.swap(queue);
    }
    for (const auto& m : batch) {
      const int n = static_cast<int>(m.data.size());
      if (m.channel == "BALL_STATE") {
        ball_state_t s;
        if (s.decode(m.data.data(), 0, n) < 0) continue;
        states[s.utime] = s;
        scorer.add_state(s, m.recv_us);
      } else if (m.channel == "BALL_TRUTH") {
        ball_truth_t t;
        if (t.decode(m.data.data(), 0, n) < 0) continue;
        truth[t.utime] = t;
        scorer.add_truth(t);
      } else if (m.channel == "PERCEPTION_STATUS") {
        status.decode(m.data.data(), 0, n);
      } else {
        on_camera(m);
      }
    }
  }
  void on_camera(const Raw& m) {
    image_array_t msg;
    if (msg.decode(m.data.data(), 0, static_cast<int>(m.data.size())) < 0) return;
    for (int c = 0; c < static_cast<int>(cams.size()); ++c) {
      if (m.channel != "CAMERA_" + cams[c].name) continue;
      perception::DecodedFrame f;
      std::string err;
      if (!perception::decode_image_array(msg, c, cams[c], f, err) || f.label.empty()) return;
      auto& px = frames[f.utime][c];
      px.clear();
      for (int v = 0; v < f.label.rows; ++v)
        for (int u = 0; u < f.label.cols; ++u)
          if (f.label.at<std::int16_t>(v, u) == 2) px.emplace_back(u, v);  // 2: ball
      scorer.add_frame(f.utime, m.recv_us);  // LCM's receive time of the image array
    }
  }
  //! Ball-labelled pixels of camera `c` within the projected disc of a ball at `p`.
  int ball_pixels(int c, const std::vector<cv::Point>& px, const Eigen::Vector3d& p, double radius_m) const {
    const Eigen::Vector3d uvz = cams[c].project(p);
    if (uvz.z() <= 0.05) return 0;
    const double r = cams[c].fx * radius_m / uvz.z() + 1.5;
    int n = 0;
    for (const auto& q : px) n += std::hypot(q.x - uvz.x(), q.y - uvz.y()) <= r;
    return n;
  }

  lcm::LCM lcm;
  std::vector<perception::CameraModel> cams;
  run::StateScorer scorer;
  std::map<std::int64_t, std::array<std::vector<cv::Point>, 3>> frames;  // frame set utime -> ball pixels
  std::map<std::int64_t, ball_state_t> states;
  std::map<std::int64_t, ball_truth_t> truth;
  perception_status_t status{};
  std::function<void(const iiwa_status_t&)> on_status;  //!< called on the receiving thread
  std::mutex mu;
  std::deque<Raw> queue;
  std::atomic<bool> stop_rx{false};
  std::thread rx;
};

//! What one closed-loop run gave.
struct ClosedLoopResult {
  run::StateScore score;       //!< every BALL_STATE against BALL_TRUTH at its utime
  int frame_sets = 0;          //!< camera frame sets (utimes of the image arrays)
  int sets_without_state = 0;  //!< frame sets for which no BALL_STATE of that utime came
  int visible = 0;             //!< ball-frames with the ball visible (from its third visible set on) or held
  int missed = 0;              //!< of those, without an estimate within 20 mm
  int thrown_n = 0;            //!< frames of the thrown ball (ballistic throughout; the dropped one bounces)
  double thrown_vel_sq = 0;
  double thrown_vel_rms() const { return thrown_n ? std::sqrt(thrown_vel_sq / thrown_n) : -1; }
  double sim_s = 0, wall_s = 0;
};

//! A ball thrown through the cameras' view (ball 0, SIM_CONTROL LAUNCH at 0.3 s); the gripper closed on
//! nothing at 0.45 s and opened at 0.75 s; a ball dropped into it (ball 1, at 1.0 s; it bounces on the palm),
//! closed on at 1.45 s and held. The arm stays braked (no controller). Perception is the simulator's only
//! lockstep participant.
ClosedLoopResult run_closed_loop(double noise, int salt) {
  const std::string url = sim::test::private_lcm_url(salt) + "&recv_buf_size=4194304";
  ClosedLoopBus bus(url);
  EXPECT_TRUE(bus.lcm.good());
  RobotKinematics kin(load_robot("iiwa7"));
  bool launched = false, closed = false;
  int wsg_step = 0;
  auto wsg = [&](std::int64_t utime, double target_mm) {
    schunk_wsg_command_t w{};
    w.utime = utime;
    w.target_position_mm = target_mm;
    w.force = 40;
    bus.lcm.publish("SCHUNK_WSG_COMMAND", &w);
    ++wsg_step;
  };
  bus.on_status = [&](const iiwa_status_t& s) {
    if (!launched) {
      JointVector q;
      for (int i = 0; i < kNumJoints; ++i) q[i] = s.joint_position_measured[i];
      const Eigen::Vector3d grasp = kin.grasp_pose(q).translation();
      sim_control_t c{};
      c.type = sim_control_t::TYPE_LAUNCH;
      c.utime = 300000;  // scheduled in sim time: the same run every time
      c.ball_id = 0;
      const double p0[3] = {0.45, 0.45, 0.8}, v0[3] = {0.0, -0.6, 3.6};
      for (int k = 0; k < 3; ++k) c.position[k] = p0[k], c.velocity[k] = v0[k];
      bus.lcm.publish("SIM_CONTROL", &c);
      c.utime = 1000000;
      c.ball_id = 1;
      for (int k = 0; k < 3; ++k) c.position[k] = grasp[k] + (k == 2 ? 0.15 : 0.0), c.velocity[k] = 0;
      bus.lcm.publish("SIM_CONTROL", &c);
      launched = true;
    }
    // Closed on nothing (at about a ball's width) and opened again: no ball may appear in the hand.
    if (wsg_step == 0 && s.utime >= 450000) wsg(s.utime, 36);
    if (wsg_step == 1 && s.utime >= 750000) wsg(s.utime, 110);
    if (wsg_step == 2 && s.utime >= 1450000) {  // closed on the ball that fell in
      wsg(s.utime, 30);
      closed = true;
    }
  };
  const std::string ns = std::to_string(noise);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t perc = spawn({g_perception_bin, "--lcm-url", url, "--robot", "iiwa7", "--lockstep-participant",
                            "perception", "--noise", ns});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sim::test::SimProcess sim({"--cameras", "--lockstep", "--participants", "perception", "--duration", "2.4",
                             "--camera-noise", ns, "--seed", "1", "--lcm-url", url});
  for (int i = 0; i < 4000 && sim.running(); ++i) {  // 40 s at most (about 5 s on a quiet machine)
    bus.drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (i == 2000 && bus.states.empty()) break;  // nothing after 20 s: perception or the sim is not up
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  bus.stop_receiving();
  bus.drain();
  ClosedLoopResult r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(sim.running()) << "juggler-sim did not finish its 2.4 s";
  EXPECT_EQ(stop(perc), 0);
  EXPECT_TRUE(closed);
  r.score = bus.scorer.finish();
  // Every frame set has its BALL_STATE, and every ball visible in it (or held) is in that state.
  std::map<int, int> visible_run;  // ball -> consecutive frame sets it was visible in
  for (const auto& [utime, pixels] : bus.frames) {
    ++r.frame_sets;
    r.sim_s = utime * 1e-6;
    const auto st = bus.states.find(utime);
    if (st == bus.states.end()) {
      ++r.sets_without_state;
      continue;
    }
    const auto tr = bus.truth.find(utime);
    if (tr == bus.truth.end()) continue;
    const ball_state_t& s = st->second;
    const ball_truth_t& t = tr->second;
    for (int b = 0; b < t.num_balls; ++b) {
      const bool held = t.phase[b] == ball_truth_t::PHASE_HELD;
      if (t.phase[b] != ball_truth_t::PHASE_FLIGHT && !held) continue;
      const Eigen::Vector3d p(t.position[b][0], t.position[b][1], t.position[b][2]);
      int px = 0;
      for (int c = 0; c < 3; ++c) px = std::max(px, bus.ball_pixels(c, pixels[c], p, t.radius[b]));
      visible_run[b] = px >= 20 ? visible_run[b] + 1 : 0;
      // From its third visible frame set on (the track's confirmation), and throughout while held, seen or
      // not.
      if (!held && visible_run[b] < 3) continue;
      ++r.visible;
      double d = 1;
      int nearest = -1;
      for (int i = 0; i < s.num_balls; ++i) {
        const double di = (Eigen::Vector3d(s.position[i][0], s.position[i][1], s.position[i][2]) - p).norm();
        if (di < d) d = di, nearest = i;
      }
      if (b == 0 && !held && nearest >= 0) {
        ++r.thrown_n;
        for (int k = 0; k < 3; ++k) r.thrown_vel_sq += std::pow(s.velocity[nearest][k] - t.velocity[b][k], 2);
      }
      if (d > 0.02 && ++r.missed <= 5)
        std::printf("  ball %d %s at t %.3f (%d px): nearest estimate %.0f mm away\n", b,
                    held ? "held" : "in flight", utime * 1e-6, px, 1e3 * d);
    }
  }
  const auto& sc = r.score;
  auto pct = [&](double q) {
    return sc.latency_ms.empty() ? -1.0
                                 : sc.latency_ms[static_cast<std::size_t>(q * (sc.latency_ms.size() - 1))];
  };
  std::printf(
      "closed loop, noise %.0f: %.2f s simulated in %.1f s wall; %d frame sets, %ld BALL_STATE (%.1f per "
      "simulated s), %d sets without a state\n  %d ball-frames visible or held, %d missed; flight: %ld, "
      "position "
      "rms %.2f mm (max %.2f), velocity rms %.3f m/s (the thrown ball's %.3f m/s); held: %ld (%ld flagged "
      "held), rms %.2f mm (max %.2f); "
      "%ld id changes, %ld spurious\n  latency last frame received -> BALL_STATE received p50 %.2f ms, p99 "
      "%.2f ms; pipeline (PERCEPTION_STATUS) p50 %.2f ms, p99 %.2f ms\n",
      noise, r.sim_s, r.wall_s, r.frame_sets, sc.states, sc.rate_hz(), r.sets_without_state, r.visible,
      r.missed, sc.flight_matched, sc.flight_rms_mm(), 1e3 * sc.flight_pos_max, sc.flight_vel_rms_mps(),
      r.thrown_vel_rms(), sc.held_matched, sc.held_flagged, sc.held_rms_mm(), 1e3 * sc.held_pos_max,
      sc.id_changes, sc.spurious, pct(0.5), pct(0.99), bus.status.latency_ms_p50, bus.status.latency_ms_p99);
  return r;
}

//! A state for every frame set, every visible or held ball in it, no ghosts, each ball one track throughout
//! (the dropped one from its fall into the hold); position and velocity within the bounds of the noise level.
void expect_closed_loop(double noise, int salt, double position_rms_mm, double thrown_velocity_rms_mps) {
  if (g_sim_bin.empty()) GTEST_SKIP() << "juggler-sim not built";
  const ClosedLoopResult r = run_closed_loop(noise, salt);
  EXPECT_GE(r.frame_sets, 140);  // 2.4 s at 60 Hz of sim time
  EXPECT_EQ(r.sets_without_state, 0);
  EXPECT_EQ(r.score.states, r.frame_sets);
  EXPECT_NEAR(r.score.rate_hz(), 60, 0.5);
  EXPECT_LE(r.score.states_without_truth,
            5);  // BALL_TRUTH (1 kHz) this busy receiver lost: those sets are not scored
  EXPECT_GE(r.visible, 120);
  EXPECT_EQ(r.missed, 0);
  EXPECT_GE(r.score.flight_matched, 80);
  EXPECT_GE(r.score.held_matched, 40);
  EXPECT_EQ(r.score.held_matched, r.score.held_frames);
  EXPECT_GE(r.score.held_flagged, r.score.held_matched - 3);  // flagged once the fingers squeeze
  EXPECT_EQ(r.score.id_changes, 0);
  EXPECT_EQ(r.score.spurious, 0);
  EXPECT_LE(r.score.flight_rms_mm(), position_rms_mm);
  EXPECT_LE(r.score.held_rms_mm(), position_rms_mm);
  EXPECT_LE(r.thrown_vel_rms(), thrown_velocity_rms_mps);
}

// The bounds: 2 mm without noise, 5 mm with the default noise (velocity: as perception_render's).
TEST(PerceptionProcess, ClosedLoopWithoutNoise) { expect_closed_loop(0, 1, 2.0, 0.05); }
TEST(PerceptionProcess, ClosedLoopWithDefaultNoise) { expect_closed_loop(1, 2, 5.0, 0.15); }

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) g_perception_bin = argv[1];
  if (argc > 2) g_sim_bin = argv[2];
  return RUN_ALL_TESTS();
}
