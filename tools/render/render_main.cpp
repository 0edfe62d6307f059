// juggler-render: renders a logged run through MuJoCo offscreen (OSMesa) to an MP4 and a contact-sheet PNG,
// with time and catch count drawn on every frame. The log is played through the viewer's state, scene and
// overlays (tools/view): the arm follows IIWA_STATUS (measured), the fingers SCHUNK_WSG_STATUS, the balls
// BALL_TRUTH (BALL_STATE when the truth is missing), in the simulator's MJCF (sim/model).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "daemon/common/robot_kdl.hpp"
#include "tools/render/offscreen.hpp"
#include "tools/view/camera_panel.hpp"
#include "tools/view/log_player.hpp"
#include "tools/view/scene.hpp"

namespace fs = std::filesystem;
using namespace juggler;

namespace {

void text_band(cv::Mat& img, const std::string& text) {
  cv::rectangle(img, {0, 0}, {img.cols, 30}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, text, {10, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// What a fitted camera keeps in view: the arm's joints and grasp point and every ball above the floor,
// sampled every 0.1 s of the log's robot clock.
std::vector<Eigen::Vector3d> points_of_run(const std::string& log, const GripperDriverConfig& wsg,
                                           const RobotDescription& robot, double floor_z) {
  view::StateFeed feed(wsg);
  view::LogPlayer player(log, feed);
  RobotKinematics kin(robot);
  std::vector<Eigen::Isometry3d> frames(kNumJoints + 1);
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d(0, 0, floor_z)};
  for (int64_t u = player.first_utime(); u <= player.last_utime(); u += 100'000) {
    player.advance_to(u);
    const view::ViewState& s = feed.state();
    kin.link_poses(s.q, frames);
    for (const auto& f : frames) pts.push_back(f.translation());
    for (const auto& b : s.drawn_balls().balls)
      if (b.p.z() > floor_z + 2 * b.radius_m && b.p.norm() < 4) pts.push_back(b.p);
  }
  return pts;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-render: render a logged run through MuJoCo offscreen (OSMesa) to an MP4 and a contact-sheet "
      "PNG\n"
      "(FILE.mp4 and FILE.png), with time and catch count on every frame and the viewer's overlays."};
  std::string log_path, out = "run.mp4", robot = "iiwa7";
  double fps = 30, speed = 1.0;
  int width = 640, height = 480;
  bool overlays_on = true;
  app.add_option("LOG", log_path, "lcm-logger file")->required();
  app.add_option("--out", out, "video file (.mp4); the contact sheet goes beside it as .png");
  app.add_option("--robot", robot, "robot description (iiwa7, iiwa14 or a YAML path)");
  app.add_option("--fps", fps, "frames per second of video")->check(CLI::Range(1.0, 120.0));
  app.add_option("--speed", speed, "robot seconds per video second")->check(CLI::PositiveNumber);
  app.add_option("--width", width, "frame width [px]")->check(CLI::Range(64, 1920));
  app.add_option("--height", height, "frame height [px]")->check(CLI::Range(48, 1080));
  app.add_option("--overlays", overlays_on,
                 "the viewer's overlays: planned hand path, flights and catch point, markers, estimates, "
                 "limit margins (true/false)");
  bool cameras = false;
  app.add_flag(
      "--cameras", cameras,
      "beside the world, the cameras' colour, depth and label images with perception's segmentation, "
      "fitted spheres and track ids (CAMERA_<name> of the log)");
  std::string perception_config, look = "plain", frame = "fixed";
  app.add_option("--perception-config", perception_config,
                 "camera rig and perception settings for --cameras (default: configs/perception.yaml)");
  app.add_option("--look", look, "plain: the simulator's colours; people: light sky, lighter floor, shadows")
      ->check(CLI::IsMember({"plain", "people"}));
  app.add_option(
         "--frame", frame,
         "fixed: the default camera; fit: a camera that keeps the arm and every ball flight of the run "
         "in view")
      ->check(CLI::IsMember({"fixed", "fit"}));
  std::string cell_config;
  app.add_option(
      "--cell-config", cell_config,
      "the cell file whose gripper section says how SCHUNK_WSG_STATUS reports the opening (default: the "
      "controller's --config in commands.json beside the log, else finger gap)");
  CLI11_PARSE(app, argc, argv);
  try {
    GripperDriverConfig wsg;  // finger gap unless the cell's driver reports base separation
    if (!cell_config.empty())
      wsg = load_gripper_driver_config(ConfigNode::load_file(cell_config)["gripper"]);
    else
      wsg = view::gripper_driver_of_run(fs::path(log_path).parent_path().string());
    std::optional<view::CameraPanel> panel;
    if (cameras)
      panel.emplace(view::CameraPanel::from_file(perception_config.empty() ? config_dir() + "/perception.yaml"
                                                                           : perception_config));
    const auto description = load_robot(robot, "manufacturer");
    if (panel) panel->set_robot(description);
    view::StateFeed feed(wsg, panel ? panel->cameras() : std::vector<perception::CameraModel>{});
    view::LogPlayer player(log_path, feed);
    if (player.first_utime() < 0)
      throw std::runtime_error("log " + log_path + " has no IIWA_STATUS to render");
    view::SceneModel scene(description, 20, look == "people" ? view::Look::kPeople : view::Look::kPlain);
    scene.model()->vis.global.offwidth = std::max(scene.model()->vis.global.offwidth, width);
    scene.model()->vis.global.offheight = std::max(scene.model()->vis.global.offheight, height);
    render::OffscreenContext gl(width, height);
    view::Renderer renderer(scene.model(), true);
    view::OverlayParams params;
    params.floor_z = scene.floor_z();
    view::OverlayBuilder overlays(description, params);
    view::OverlayToggles on;
    on.help = false;
    if (!overlays_on) on = view::OverlayToggles{false, false, false, false, false, false};
    mjvCamera cam;
    view::default_camera(&cam);
    if (frame == "fit")
      view::fit_camera(&cam, points_of_run(log_path, wsg, description, scene.floor_z()),
                       static_cast<double>(width) / height, scene.model()->vis.global.fovy, 0.06);
    // with --cameras the panel (3 x 3 tiles of 4:3) stands right of the world, as high as it
    const int panel_w = panel ? height * 4 / 3 : 0;
    const cv::Size video_size(width + panel_w, height);

    const int64_t t0 = player.first_utime(), t1 = player.last_utime();
    const int frames = std::max(1, static_cast<int>(1e-6 * static_cast<double>(t1 - t0) / speed * fps) + 1);
    if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path());
    cv::VideoWriter video(out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, video_size);
    if (!video.isOpened())
      throw std::runtime_error("cannot open video " + out + " for writing (FFmpeg mp4v)");
    std::vector<cv::Mat> sheet;
    const int sheet_n = 12;
    const mjrRect viewport{0, 0, width, height};
    for (int f = 0; f < frames; ++f) {
      const int64_t u = t0 + static_cast<int64_t>(static_cast<double>(f) / fps * speed * 1e6);
      player.advance_to(u);
      const view::ViewState& s = feed.state();
      scene.apply(s);
      view::Hud hud;
      hud.show_margins = on.margins && s.has_arm;
      hud.margins = view::joint_margins(s, description);
      renderer.draw(viewport, scene, cam, overlays.build(s, on), hud);
      cv::Mat img = renderer.read(viewport);
      char text[160];
      std::snprintf(text, sizeof text, "t = %6.2f s   catches %d   drops %d",
                    1e-6 * static_cast<double>(u - t0), s.catches, s.drops);
      text_band(img, text);
      if (panel) {
        cv::Mat both(video_size, CV_8UC3, cv::Scalar(20, 20, 20)), tiles;
        img.copyTo(both(cv::Rect(0, 0, width, height)));
        cv::resize(panel->compose(s), tiles, cv::Size(panel_w, height), 0, 0, cv::INTER_AREA);
        tiles.copyTo(both(cv::Rect(width, 0, panel_w, height)));
        img = both;
      }
      video.write(img);
      if (frames <= sheet_n || f % std::max(1, frames / sheet_n) == 0)
        if (static_cast<int>(sheet.size()) < sheet_n) sheet.push_back(img.clone());
      if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rjuggler-render: frame %d/%d", f + 1, frames);
    }
    video.release();
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    const std::string damage = player.damage();
    if (!damage.empty())
      std::cerr << "juggler-render: WARNING: " << damage << "; rendered the readable part\n";
    // Contact sheet: 4 x 3 tiles of half size.
    const int tw = video_size.width / 2, th = video_size.height / 2;
    cv::Mat contact(3 * th, 4 * tw, CV_8UC3, cv::Scalar(255, 255, 255));
    for (size_t i = 0; i < sheet.size(); ++i) {
      cv::Mat tile;
      cv::resize(sheet[i], tile, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
      tile.copyTo(contact(cv::Rect(static_cast<int>(i % 4) * tw, static_cast<int>(i / 4) * th, tw, th)));
    }
    const std::string png = fs::path(out).replace_extension(".png").string();
    if (!cv::imwrite(png, contact)) throw std::runtime_error("cannot write " + png);
    std::cout << out << "\n" << png << "\n";
    std::cerr << "juggler-render: " << frames << " frames at " << fps << " fps, " << video_size.width << "x"
              << video_size.height << "\n";
    if (!damage.empty()) return 3;
  } catch (const std::exception& e) {
    std::cerr << "juggler-render: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
