#include "tools/view/camera_panel.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "daemon/perception/gripper.hpp"

namespace juggler::view {

CameraPanel::CameraPanel(perception::PerceptionConfig config) : pipe_(std::move(config)) {}

CameraPanel CameraPanel::from_file(const std::string& config_path) {
  return CameraPanel(perception::load_perception_config(ConfigNode::load_file(config_path)));
}

void CameraPanel::set_robot(const RobotDescription& robot) {
  robot_ = std::make_unique<RobotDescription>(robot);
  kin_ = std::make_unique<RobotKinematics>(robot);
}

int nearest_track(const BallSet& estimates, const Eigen::Vector3d& p, double max_m) {
  int id = -1;
  double best = max_m;
  for (const auto& b : estimates.balls) {
    const double d = (b.p - p).norm();
    if (d <= best) best = d, id = b.id;
  }
  return id;
}

void CameraPanel::fit(const ViewState& s) {
  perception::FrameSet set;
  for (const auto& cam : cameras()) {
    const auto it = s.cameras.find(cam.name);
    if (it == s.cameras.end()) continue;
    set.utime = std::max(set.utime, it->second.utime);
    set.frames.push_back(it->second);
  }
  if (set.frames.empty() || set.utime == fitted_utime_) return;
  fitted_utime_ = set.utime;
  std::vector<perception::ExclusionBox> boxes;
  if (kin_ && s.has_arm && s.has_gripper && pipe_.config().remove_gripper_points)
    boxes = perception::gripper_boxes(robot_->gripper, kin_->grasp_pose(s.q), s.gap_mm);
  detections_ = pipe_.process(set, boxes).detections;
}

namespace {

// A depth image [m] in false colour (near warm, far cool), missing pixels black.
cv::Mat depth_tile(const cv::Mat& depth_m) {
  cv::Mat scaled, colour;
  depth_m.convertTo(scaled, CV_8U, -255.0 / 4.0, 255.0);  // 0 .. 4 m
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), depth_m <= 0);
  return colour;
}

// Labels: background grey, robot orange, balls yellow, anything else white.
cv::Mat label_tile(const cv::Mat& label, int ball_label) {
  cv::Mat out(label.size(), CV_8UC3, cv::Scalar(60, 60, 60));
  out.setTo(cv::Scalar(30, 120, 230), label == 1);
  out.setTo(cv::Scalar(30, 210, 240), label == ball_label);
  out.setTo(cv::Scalar(255, 255, 255), label > ball_label);
  return out;
}

cv::Mat blank(const cv::Size& size, const std::string& what) {
  cv::Mat m(size, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::putText(m, what, {10, size.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(200, 200, 200), 1,
              cv::LINE_AA);
  return m;
}

}  // namespace

cv::Mat CameraPanel::compose(const ViewState& s, int tile_w, int tile_h) {
  fit(s);
  const auto& cams = cameras();
  cv::Mat panel(tile_h * static_cast<int>(std::max<size_t>(1, cams.size())), 3 * tile_w, CV_8UC3,
                cv::Scalar(20, 20, 20));
  for (size_t i = 0; i < cams.size(); ++i) {
    const auto& cam = cams[i];
    const cv::Size size(cam.width, cam.height);
    const auto it = s.cameras.find(cam.name);
    std::array<cv::Mat, 3> tiles;
    if (it == s.cameras.end()) {
      tiles = {blank(size, cam.name + ": no frame"), blank(size, ""), blank(size, "")};
    } else {
      const perception::DecodedFrame& f = it->second;
      cv::Mat colour;
      if (!f.rgb.empty())
        cv::cvtColor(f.rgb, colour, cv::COLOR_RGB2BGR);
      else
        colour = blank(size, "no colour image");
      const cv::Mat mask = pipe_.mask(f);
      if (!mask.empty()) {  // the segmented ball pixels, tinted magenta
        cv::Mat tint(colour.size(), CV_8UC3, cv::Scalar(255, 0, 255));
        cv::Mat mixed;
        cv::addWeighted(colour, 0.4, tint, 0.6, 0, mixed);
        mixed.copyTo(colour, mask);
      }
      tiles[0] = colour;
      tiles[1] = f.depth_m.empty() ? blank(size, "no depth image") : depth_tile(f.depth_m);
      tiles[2] =
          f.label.empty() ? blank(size, "no label image") : label_tile(f.label, pipe_.config().ball_label);
    }
    // the fitted spheres where they project, with the track they belong to
    for (const auto& d : detections_) {
      const Eigen::Vector3d uvz = cam.project(d.center);
      if (uvz.z() <= 0) continue;
      const int r = std::max(2, static_cast<int>(cam.fx * pipe_.config().ball_radius_m / uvz.z()));
      const cv::Point c(static_cast<int>(std::lround(uvz.x())), static_cast<int>(std::lround(uvz.y())));
      const int id = nearest_track(s.estimates, d.center);
      const std::string label = id >= 0 ? "id " + std::to_string(id) : "id ?";
      for (auto& t :
           tiles) {  // just outside the sphere's outline, so that its segmented pixels stay in sight
        cv::circle(t, c, r + 2, cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
        cv::putText(t, label, c + cv::Point(r + 3, -r), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 255, 0),
                    1, cv::LINE_AA);
      }
    }
    for (int k = 0; k < 3; ++k) {
      cv::Mat tile;
      cv::resize(tiles[static_cast<size_t>(k)], tile, cv::Size(tile_w, tile_h), 0, 0, cv::INTER_AREA);
      static const char* kinds[3] = {"colour", "depth", "label"};
      cv::putText(tile, cam.name + " " + kinds[k], {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      tile.copyTo(panel(cv::Rect(k * tile_w, static_cast<int>(i) * tile_h, tile_w, tile_h)));
    }
  }
  return panel;
}

}  // namespace juggler::view
