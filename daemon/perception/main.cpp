// juggler-perception: CAMERA_<name> image arrays in, BALL_STATE (per frame set) and PERCEPTION_STATUS (10 Hz)
// out. Uses IIWA_STATUS and SCHUNK_WSG_STATUS, when present, to remove the gripper's points and to know a
// held ball. Bad input is counted and reported on the status; the process carries on with the cameras it has.
#include <poll.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/lockstep_ack_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>

#include "daemon/bus/checked_subscriptions.hpp"
#include "daemon/common/gripper_driver.hpp"
#include "daemon/common/lcm_url.hpp"
#include "daemon/common/robot_kdl.hpp"
#include "daemon/perception/gripper.hpp"
#include "daemon/perception/perception.hpp"
#include "daemon/perception/translate.hpp"

using namespace juggler;
using namespace juggler::perception;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

class Node {
 public:
  Node(lcm::LCM& lcm, const PerceptionConfig& cfg, std::optional<RobotDescription> robot,
       std::string participant, GripperDriverConfig wsg)
      : lcm_(lcm),
        participant_(std::move(participant)),
        wsg_(wsg),
        pipe_(cfg),
        frames_(static_cast<int>(cfg.cameras.size()), static_cast<std::int64_t>(cfg.camera_timeout_s * 1e6)),
        robot_(std::move(robot)) {
    if (robot_) kin_ = std::make_unique<RobotKinematics>(*robot_);
  }

  void on_camera(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    try {
      const std::string name = channel.substr(7);  // after "CAMERA_"
      const auto& cams = pipe_.config().cameras;
      const auto it =
          std::find_if(cams.begin(), cams.end(), [&](const CameraModel& c) { return c.name == name; });
      if (it == cams.end()) {
        note("ignoring " + channel + ": no such camera in the config");
        return;
      }
      const int index = static_cast<int>(it - cams.begin());
      juggler::image_array_t msg;
      if (msg.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) {
        frames_.reject(index, "undecodable (truncated or wrong type)");
        note(channel + ": undecodable message (truncated or wrong type)");
        return;
      }
      DecodedFrame f;
      std::string err;
      if (!decode_image_array(msg, index, *it, f, err)) {
        frames_.reject(index, err);
        note(channel + ": rejected: " + err);
        return;
      }
      newest_utime_ = std::max(newest_utime_, f.utime);
      last_frame_wall_ = std::chrono::steady_clock::now();
      if (auto set = frames_.add(std::move(f))) take(std::move(*set));
    } catch (const std::exception& e) {
      note(channel + ": error: " + e.what());
    }
  }

  //! Lockstep on a lab bus of its own: LOCKSTEP_ACK goes there.
  void set_ack_bus(lcm::LCM* bus) { ack_bus_ = bus; }
  //! The cameras' own LCM instance when they are not on the robot bus (lockstep waits on it for a due set).
  void set_camera_bus(lcm::LCM* bus) { camera_bus_ = bus; }

  void on_iiwa(const lcm::ReceiveBuffer*, const std::string&, const juggler::iiwa_status_t* s) {
    newest_utime_ = std::max(newest_utime_, s->utime);
    const std::int64_t previous_utime = status_utime_;
    status_utime_ = s->utime;
    if (kin_ && s->num_joints == kNumJoints) {
      JointVector q, qd;
      for (int i = 0; i < kNumJoints; ++i) {
        q[i] = s->joint_position_measured[i];
        qd[i] = s->joint_velocity_estimated[i];
      }
      if (q.allFinite() && qd.allFinite()) {
        grasp_pose_ = kin_->grasp_pose(q);
        grasp_twist_ = kin_->jacobian(q) * qd;
        have_arm_ = true;
      }
    }
    if (!participant_.empty()) {
      // Lockstep: the set of this instant, if one is due, is processed with the arm's state of this instant
      // (and the gripper's as of the status before), before the simulator may step on.
      if (camera_bus_) wait_for_due_set(previous_utime, s->utime);
      if (held_ && held_->utime <= status_utime_) process_held();
      juggler::lockstep_ack_t ack;
      ack.utime = s->utime;
      ack.participant = participant_;
      (ack_bus_ ? *ack_bus_ : lcm_).publish("LOCKSTEP_ACK", &ack);
    }
  }

  void on_wsg(const lcm::ReceiveBuffer*, const std::string&, const juggler::schunk_wsg_status_t* s) {
    // The cell's driver may report base separation (drake-schunk-driver): the finger gap is what counts.
    opening_mm_ = wsg_.to_gap_mm(s->actual_position_mm);
    force_n_ = s->actual_force;
    have_wsg_ = true;
  }

  //! A set still incomplete `wait` after its last frame is processed with what it has (lost datagrams); so is
  //! a set held that long for its status (lockstep).
  void flush_stale(std::chrono::milliseconds wait) {
    const auto now = std::chrono::steady_clock::now();
    if (held_ && now - held_since_ >= wait) process_held();
    if (now - last_frame_wall_ < wait) return;
    if (auto set = frames_.flush()) take(std::move(*set));
  }

  void publish_status() {
    std::vector<double> lat(latency_.begin(), latency_.end());
    LatencyStats ls;
    if (!lat.empty()) {
      std::sort(lat.begin(), lat.end());
      ls.p50_ms = lat[lat.size() / 2];
      ls.p99_ms = lat[std::min(lat.size() - 1, static_cast<std::size_t>(0.99 * lat.size()))];
    }
    std::string msg = last_message_;
    for (int i = 0; i < static_cast<int>(pipe_.config().cameras.size()); ++i)
      if (!frames_.camera_ok(i, newest_utime_))
        msg = "camera " + pipe_.config().cameras[i].name + " not ok; " + msg;
    const auto s =
        to_status(pipe_.config().cameras, frames_, newest_utime_, pipe_.tracker().num_confirmed(), ls, msg);
    lcm_.publish("PERCEPTION_STATUS", &s);
  }

 private:
  // A set to process. Lockstep: the images of instant t leave the simulator before the status of t; a set
  // waits for the status of its instant and is processed in its handler, with the state every run has then.
  void take(FrameSet set) {
    last_set_utime_ = std::max(last_set_utime_, set.utime);
    if (!participant_.empty() && set.utime > status_utime_) {
      if (held_) process_held();  // (a newer set before the status of the held one: statuses lost)
      held_ = std::move(set);
      held_since_ = std::chrono::steady_clock::now();
      return;
    }
    process(set);
  }

  // Lockstep with the cameras on a port of their own: their images of instant t and the status of t arrive on
  // two sockets in either order. When a set is due by this status (the rig's rate and the simulator's
  // schedule, frame_set_due), handle the camera port until it is in, at most kDueWait of wall time (then what
  // is there is used, and counted).
  void wait_for_due_set(std::int64_t previous_utime, std::int64_t utime) {
    if (!frame_set_due(previous_utime, utime, pipe_.config().frame_rate_hz)) return;
    const auto until = std::chrono::steady_clock::now() + kDueWait;
    while (last_set_utime_ <= previous_utime) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        ++due_sets_missed_;
        note("lockstep: the frame set due by " + std::to_string(utime) + " us was not complete after " +
             std::to_string(kDueWait.count()) + " ms (" + std::to_string(due_sets_missed_) + " so far)");
        if (auto set = frames_.flush()) take(std::move(*set));
        return;
      }
      camera_bus_->handleTimeout(static_cast<int>(left.count()));
    }
  }

  void process_held() {
    FrameSet set = std::move(*held_);
    held_.reset();
    process(set);
  }

  void process(const FrameSet& set) {
    std::vector<ExclusionBox> boxes;
    GripperState grip;
    if (robot_ && have_arm_ && have_wsg_) {
      if (pipe_.config().remove_gripper_points)
        boxes = gripper_boxes(robot_->gripper, grasp_pose_, opening_mm_);
      const auto& c = pipe_.config();
      grip = gripper_state(grasp_pose_, grasp_twist_, opening_mm_, force_n_, c.ball_radius_m,
                           c.gripper_ball_width_tol_mm, c.gripper_min_force_n);
    }
    const PipelineResult r = pipe_.process(set, boxes, grip);
    latency_.push_back(r.latency_ms);
    if (latency_.size() > 300) latency_.pop_front();
    const auto msg = to_ball_state(pipe_.tracker(), set.utime);
    lcm_.publish("BALL_STATE", &msg);
  }

  void note(const std::string& m) {
    if (m != last_message_) spdlog::warn("{}", m);
    last_message_ = m;
  }

  lcm::LCM& lcm_;
  static constexpr std::chrono::milliseconds kDueWait{100};
  lcm::LCM* ack_bus_ = nullptr;
  lcm::LCM* camera_bus_ = nullptr;
  std::string participant_;
  GripperDriverConfig wsg_;
  Pipeline pipe_;
  FrameSetAssembler frames_;
  std::optional<RobotDescription> robot_;
  std::unique_ptr<RobotKinematics> kin_;
  Eigen::Isometry3d grasp_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> grasp_twist_ = Eigen::Matrix<double, 6, 1>::Zero();
  double opening_mm_ = 110, force_n_ = 0;
  bool have_arm_ = false, have_wsg_ = false;
  std::int64_t newest_utime_ = 0;
  std::int64_t status_utime_ = -1;    // the newest IIWA_STATUS's utime
  std::int64_t last_set_utime_ = -1;  // the newest set's utime, taken or held
  std::int64_t due_sets_missed_ = 0;  // lockstep: sets waited for in vain
  std::optional<FrameSet> held_;      // lockstep: a complete set waiting for the status of its instant
  std::chrono::steady_clock::time_point held_since_;
  std::deque<double> latency_;
  std::chrono::steady_clock::time_point last_frame_wall_;
  std::string last_message_ = "ok";
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-perception: ball states from the depth cameras"};
  std::string config = config_dir() + "/perception.yaml";
  std::string robot = "iiwa7";
  std::string url;
  std::string segmentation;
  double status_hz = 10;
  std::string participant;
  double noise = -1;
  std::string cell_config;
  app.add_option("--config", config, "cameras + perception config (YAML)");
  app.add_option(
      "--cell-config", cell_config,
      "the cell's configuration (configs/controller.yaml or configs/cells/<cell>.yaml): its section "
      "gripper says how SCHUNK_WSG_STATUS reports the opening (default: finger gap)");
  app.add_option("--robot", robot,
                 "robot description for the gripper (iiwa7, iiwa14, a .yaml path, or none)");
  app.add_option(
      "--lcm-url", url,
      "LCM URL (default: $LCM_DEFAULT_URL or LCM's default group; udpm gets a 4 MB receive buffer)");
  app.add_option("--segmentation", segmentation, "override perception.segmentation: label or color")
      ->check(CLI::IsMember({"label", "color"}));
  app.add_option("--status-hz", status_hz, "PERCEPTION_STATUS rate [Hz]")->check(CLI::Range(0.1, 1000.0));
  app.add_option(
      "--lockstep-participant", participant,
      "answer each IIWA_STATUS with LOCKSTEP_ACK under this name (juggler-sim --participants NAME)");
  std::string lockstep_url, camera_url;
  app.add_option(
      "--camera-lcm-url", camera_url,
      "LCM URL of the cameras' images (CAMERA_<name>; default: --lcm-url); udpm gets a 4 MB receive "
      "buffer");
  app.add_option(
      "--lockstep-lcm-url", lockstep_url,
      "the lab bus for LOCKSTEP_ACK, joined only with --lockstep-participant (default: --lcm-url)");
  app.add_option(
         "--noise", noise,
         "depth noise scale the cameras carry (0: noiseless; 1: the default model); scales the sphere "
         "fit's inlier threshold (not below 3 mm) and the depth noise assumed in the detections' covariance")
      ->check(CLI::Range(0.0, 10.0));
  double ball_radius = 0;
  app.add_option("--ball-radius", ball_radius,
                 "[m] the balls' known radius (overrides perception.ball_radius_m)")
      ->check(CLI::Range(0.005, 0.05));
  CLI11_PARSE(app, argc, argv);

  PerceptionConfig cfg;
  std::optional<RobotDescription> desc;
  GripperDriverConfig wsg;
  try {
    if (!cell_config.empty()) wsg = load_gripper_driver_config(ConfigNode::load_file(cell_config)["gripper"]);
    cfg = load_perception_config(ConfigNode::load_file(config));
    if (ball_radius > 0)
      cfg.ball_radius_m = cfg.detector.fit.radius_m = cfg.tracker.ball_radius_m = ball_radius;
    if (segmentation == "label") cfg.segmentation = Segmentation::kLabel;
    if (segmentation == "color") cfg.segmentation = Segmentation::kColor;
    if (robot != "none") desc = load_robot(robot);
    if (noise >= 0) {
      cfg.detector.fit.inlier_threshold_m = std::max(0.003, cfg.detector.fit.inlier_threshold_m * noise);
      cfg.detector.depth_sigma_coeff_per_m *= noise;
    }
  } catch (const std::exception& e) {
    spdlog::error("juggler-perception: {}", e.what());
    return 2;
  }
  // Image arrays are large: a bigger kernel receive buffer keeps udpm from dropping fragments.
  // Without --lcm-url, the group every other process uses: LCM_DEFAULT_URL, else LCM's default.
  url = juggler::lcm_url::with_receive_buffer(url, 4 << 20);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    spdlog::error("juggler-perception: LCM is not good (url '{}'); a multicast route may be missing", url);
    return 3;
  }
  std::unique_ptr<lcm::LCM> ack_bus;  // publish only
  if (!participant.empty() && !lockstep_url.empty() && lockstep_url != url) {
    ack_bus = std::make_unique<lcm::LCM>(lockstep_url);
    if (!ack_bus->good()) {
      spdlog::error("juggler-perception: LCM is not good on the lockstep bus '{}'", lockstep_url);
      return 3;
    }
  }
  // The cameras' port, when it is not the robot bus: subscribed before the robot bus, so that once perception
  // answers a status it hears every frame after it.
  std::unique_ptr<lcm::LCM> camera_bus;
  if (!camera_url.empty()) {
    camera_url = juggler::lcm_url::with_receive_buffer(camera_url, 4 << 20);
    if (camera_url != url) {
      camera_bus = std::make_unique<lcm::LCM>(camera_url);
      if (!camera_bus->good()) {
        spdlog::error("juggler-perception: LCM is not good on the camera port '{}'", camera_url);
        return 3;
      }
    }
  }
  // Only the channels subscribed wake perception's receive threads (not the commands, plans, ball states).
  juggler::bus::ReceiveFilter filter(lcm, url);
  std::unique_ptr<juggler::bus::ReceiveFilter> camera_filter;
  if (camera_bus) camera_filter = std::make_unique<juggler::bus::ReceiveFilter>(*camera_bus, camera_url);
  Node node(lcm, cfg, desc, participant, wsg);
  node.set_ack_bus(ack_bus.get());
  node.set_camera_bus(camera_bus.get());
  (camera_filter ? *camera_filter : filter).allow("CAMERA_.*");
  (camera_bus ? *camera_bus : lcm).subscribe("CAMERA_.*", &Node::on_camera, &node);
  // Malformed robot status is counted and dropped, never decoded into the pipeline (daemon/bus).
  juggler::bus::CheckedSubscriptions subs(lcm, &filter);
  subs.add<juggler::iiwa_status_t>(
      "IIWA_STATUS",
      [&](const juggler::iiwa_status_t& m, const std::string& ch) { node.on_iiwa(nullptr, ch, &m); }, 1);
  subs.add<juggler::schunk_wsg_status_t>(
      "SCHUNK_WSG_STATUS",
      [&](const juggler::schunk_wsg_status_t& m, const std::string& ch) { node.on_wsg(nullptr, ch, &m); }, 1);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  spdlog::info("juggler-perception: {}", filter.describe());
  if (camera_filter) spdlog::info("juggler-perception: {}", camera_filter->describe());
  spdlog::info("juggler-perception: {} cameras, segmentation {}, config {}", cfg.cameras.size(),
               cfg.segmentation == Segmentation::kLabel ? "label" : "color", config);
  const auto period = std::chrono::duration<double>(1.0 / status_hz);
  auto next_status = std::chrono::steady_clock::now();
  while (!g_stop) {
    if (camera_bus) {  // both buses: handle whichever has a message, waiting up to 10 ms
      pollfd fds[2] = {{lcm.getFileno(), POLLIN, 0}, {camera_bus->getFileno(), POLLIN, 0}};
      if (poll(fds, 2, 10) > 0) {
        if (fds[1].revents & POLLIN) camera_bus->handle();
        if (fds[0].revents & POLLIN) lcm.handle();
      }
    } else {
      lcm.handleTimeout(10);
    }
    node.flush_stale(std::chrono::milliseconds(30));
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_status) {  // status pacing only: no robot decision reads the wall clock
      node.publish_status();
      next_status = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    }
  }
  return 0;
}
