// juggler-view in a real window under Xvfb: a log written here (the arm in pose A, then pose B; a ball at
// rest beside it) is played and screenshots are taken with --screenshot/--at; then the same from the live
// bus. Each shot's view camera (PATH.json) projects the known 3-D positions into the image: the arm's links
// must be drawn in the arm's colour where the messages put them, the ball in the ball's colour, and the
// places they are not (pose A's links in the shot of pose B, the space above the ball) must show neither.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "daemon/common/robot_kdl.hpp"
#include "tests/tools/proc.hpp"
#include "tests/view/view_messages.hpp"
#include "tools/view/scene.hpp"

namespace fs = std::filesystem;
using namespace juggler;
using namespace viewtest;

namespace {

const Eigen::Vector3d kBall{0.55, -0.45, 0.35};  // at rest, clear of both poses

JointVector pose_a() {
  JointVector q;
  q << 0.0, 0.5, 0.0, -1.0, 0.0, 0.6, 0.0;
  return q;
}
JointVector pose_b() {
  JointVector q;
  q << 1.3, -0.4, 0.0, -0.6, 0.0, 0.5, 0.0;
  return q;
}

struct Shot {
  cv::Mat img;
  mjvGLCamera cam{};
  int width = 0, height = 0;
};

Shot load_shot(const std::string& png) {
  Shot s;
  s.img = cv::imread(png);
  std::ifstream in(fs::path(png).replace_extension(".json"));
  const auto j = nlohmann::json::parse(in);
  s.width = j["width"];
  s.height = j["height"];
  for (int i = 0; i < 3; ++i) {
    s.cam.pos[i] = j["pos"][i];
    s.cam.forward[i] = j["forward"][i];
    s.cam.up[i] = j["up"][i];
  }
  s.cam.frustum_center = j["frustum"]["center"];
  s.cam.frustum_bottom = j["frustum"]["bottom"];
  s.cam.frustum_top = j["frustum"]["top"];
  s.cam.frustum_near = j["frustum"]["near"];
  s.cam.frustum_far = j["frustum"]["far"];
  return s;
}

// The mean colour (BGR) of the 5x5 pixels around where `p` projects.
cv::Vec3d colour_at(const Shot& s, const Eigen::Vector3d& p) {
  double col = 0, row = 0;
  EXPECT_TRUE(view::project_to_pixel(s.cam, s.width, s.height, p, &col, &row));
  const int c = static_cast<int>(col), r = static_cast<int>(row);
  EXPECT_TRUE(c >= 2 && r >= 2 && c < s.img.cols - 2 && r < s.img.rows - 2)
      << "off the image: " << c << "," << r;
  cv::Vec3d sum(0, 0, 0);
  for (int dr = -2; dr <= 2; ++dr)
    for (int dc = -2; dc <= 2; ++dc)
      sum += cv::Vec3d(
          s.img.at<cv::Vec3b>(std::clamp(r + dr, 0, s.img.rows - 1), std::clamp(c + dc, 0, s.img.cols - 1)));
  return sum / 25.0;
}

// The arm's capsules are orange (0.9, 0.45, 0.1), the balls yellow (0.95, 0.8, 0.1); the floor grey-green and
// the sky black.
// Compared by hue, as the shading changes the brightness: orange has red well above green above blue, yellow
// red and green close together above blue.
bool is_arm(const cv::Vec3d& bgr) { return bgr[2] > 50 && bgr[2] > 1.4 * bgr[1] && bgr[1] > 1.5 * bgr[0]; }
bool is_ball(const cv::Vec3d& bgr) { return bgr[2] > 60 && bgr[1] > 0.7 * bgr[2] && bgr[1] > 2 * bgr[0]; }

// Midpoints of links 3..6 at q: where the capsules are thickest on screen and nothing else is.
std::vector<Eigen::Vector3d> link_midpoints(const JointVector& q) {
  RobotKinematics kin(robot());
  std::vector<Eigen::Isometry3d> f(kNumJoints + 1);
  kin.link_poses(q, f);
  std::vector<Eigen::Vector3d> out;
  for (size_t j = 2; j < 6; ++j) out.push_back(0.5 * (f[j].translation() + f[j + 1].translation()));
  return out;
}

class ViewWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("juggler_view_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::create_directories(kShots);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string path(const std::string& n) const { return (dir_ / n).string(); }

  // juggler-view ARGS under xvfb-run; the exit status.
  int view(std::vector<std::string> args, const std::string& name, double timeout_s = 90) {
    std::vector<std::string> argv = {"xvfb-run", "-a", "-s", "-screen 0 1024x768x24", JUGGLER_VIEW_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    return testproc::run(argv, timeout_s, path(name + ".out"), path(name + ".err"));
  }

  // Checks a shot of pose `q` (and pose `other` absent) with the ball at rest at kBall; the points checked
  // are marked on a copy beside it (NAME-checked.png: green the pose, red the other pose, white the ball).
  void check_shot(const std::string& png, const JointVector& q, const JointVector& other) {
    const Shot s = load_shot(png);
    ASSERT_FALSE(s.img.empty()) << png;
    cv::Mat marked = s.img.clone();
    auto mark = [&](const Eigen::Vector3d& p, const cv::Scalar& c) {
      double col = 0, row = 0;
      if (view::project_to_pixel(s.cam, s.width, s.height, p, &col, &row))
        cv::drawMarker(marked, cv::Point(static_cast<int>(col), static_cast<int>(row)), c, cv::MARKER_CROSS,
                       12, 2);
    };
    for (const auto& p : link_midpoints(q)) mark(p, cv::Scalar(0, 255, 0));
    for (const auto& p : link_midpoints(other)) mark(p, cv::Scalar(0, 0, 255));
    mark(kBall, cv::Scalar(255, 255, 255));
    mark(kBall + Eigen::Vector3d(0, 0, 0.2), cv::Scalar(255, 255, 255));
    cv::imwrite((fs::path(png).parent_path() / (fs::path(png).stem().string() + "-checked.png")).string(),
                marked);
    for (const auto& p : link_midpoints(q)) {
      const auto c = colour_at(s, p);
      EXPECT_TRUE(is_arm(c)) << png << ": no arm where a link of the pose is, colour (BGR) " << c;
    }
    int other_empty = 0;  // the poses overlap in places; most of the other pose's links must be gone
    for (const auto& p : link_midpoints(other)) other_empty += !is_arm(colour_at(s, p));
    EXPECT_GE(other_empty, 3) << png << ": the arm of the other pose is drawn too";
    const auto ball = colour_at(s, kBall);
    EXPECT_TRUE(is_ball(ball)) << png << ": no ball at the ball's centre, colour (BGR) " << ball;
    const auto above = colour_at(s, kBall + Eigen::Vector3d(0, 0, 0.2));
    EXPECT_FALSE(is_ball(above) || is_arm(above)) << png << ": something drawn above the ball: " << above;
  }

  fs::path dir_;
  const fs::path kShots = "/tmp/view-shots";
};

}  // namespace

TEST_F(ViewWindow, ALogsPosesAndBallAreDrawnWhereTheMessagesSay) {
  const std::string log = path("poses.lcmlog");
  {
    lcm::LogFile out(log, "w");
    ASSERT_TRUE(out.good());
    int64_t wall = 1'000'000;
    auto write = [&](const std::string& ch, const std::vector<uint8_t>& bytes) {
      lcm::LogEvent e{};
      e.timestamp = wall;
      e.channel = ch;
      e.datalen = static_cast<int32_t>(bytes.size());
      e.data = const_cast<uint8_t*>(bytes.data());
      out.writeEvent(&e);
    };
    for (int i = 0; i <= 100; ++i, wall += 10'000) {
      const int64_t u = 3'000'000 + i * 10'000;
      write("IIWA_STATUS", encode(status(u, i < 50 ? pose_a() : pose_b())));
      write("SCHUNK_WSG_STATUS", encode(wsg(u, 80)));
      write("BALL_TRUTH", encode(truth(u, {{0, {kBall.x(), kBall.y(), kBall.z()}, {0, 0, 0}}})));
    }
  }
  const std::string a = (kShots / "log-pose-a.png").string(), b = (kShots / "log-pose-b.png").string();
  ASSERT_EQ(view({log, "--screenshot", a, "--at", "0.2", "--width", "800", "--height", "600"}, "a"), 0)
      << testproc::read_file(path("a.err"));
  ASSERT_EQ(view({log, "--screenshot", b, "--at", "0.8", "--width", "800", "--height", "600"}, "b"), 0)
      << testproc::read_file(path("b.err"));
  check_shot(a, pose_a(), pose_b());
  check_shot(b, pose_b(), pose_a());
}

TEST_F(ViewWindow, TheLiveBusIsDrawnAndNothingIsPublished) {
  const std::string url = testproc::private_lcm_url(41);
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  std::atomic<bool> stop{false};
  struct Counter {
    std::vector<std::string> foreign;  // channels the test did not publish on
    void on(const lcm::ReceiveBuffer*, const std::string& ch) {
      if (ch != "IIWA_STATUS" && ch != "SCHUNK_WSG_STATUS" && ch != "BALL_TRUTH" && ch != "LCM_SELF_TEST")
        foreign.push_back(ch);  // LCM_SELF_TEST: liblcm's own udpm check when an instance starts
    }
  } counter;
  bus.subscribe(".*", &Counter::on, &counter);
  std::thread publisher([&]() {
    int64_t u = 0;
    while (!stop) {
      const auto s = status(u, pose_b());
      bus.publish("IIWA_STATUS", &s);
      const auto w = wsg(u, 80);
      bus.publish("SCHUNK_WSG_STATUS", &w);
      const auto t = truth(u, {{0, {kBall.x(), kBall.y(), kBall.z()}, {0, 0, 0}}});
      bus.publish("BALL_TRUTH", &t);
      while (bus.handleTimeout(10) > 0) {
      }
      u += 10'000;
    }
  });
  const std::string shot = (kShots / "live-pose-b.png").string();
  const int rc = view(
      {"--lcm-url", url, "--screenshot", shot, "--at", "2.0", "--width", "800", "--height", "600"}, "live");
  stop = true;
  publisher.join();
  ASSERT_EQ(rc, 0) << testproc::read_file(path("live.err"));
  check_shot(shot, pose_b(), pose_a());
  EXPECT_TRUE(counter.foreign.empty()) << "juggler-view published on the bus: " << counter.foreign.front();
}
