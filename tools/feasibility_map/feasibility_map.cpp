#include "tools/feasibility_map/feasibility_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace juggler::feasibility_map {

using planner::EnvelopeEntry;
using planner::PlannerConfig;

FingerMotion motion_for_closing(const PlannerConfig& cfg, double closing_s) {
  const auto& g = cfg.gripper;
  const double travel_mm = g.open_width_mm - g.ball_diameter_mm;
  const double moving_s = closing_s - g.latency_s;
  if (!(moving_s > 0)) throw std::invalid_argument("a closing time must exceed the gripper latency");
  FingerMotion m;  // the data sheet's trapezoid and servo
  m.name = "closing " + std::to_string(1e3 * closing_s).substr(0, 4) + " ms";
  m.accel_mm_s2 = 2 * travel_mm / (moving_s * moving_s);  // from rest, accelerating all the way
  m.speed_mm_s = std::max(420.0, 2 * m.accel_mm_s2 * moving_s);
  return m;
}

Grid default_grid(const RobotDescription& wsg50_robot, const PlannerConfig& cfg) {
  Grid g;
  g.arms = {{"manufacturer", "manufacturer", 1},
            {"manufacturer x2", "manufacturer", 2},
            {"manufacturer x4", "manufacturer", 4},
            {"datasheet", "datasheet", 1},
            {"seed", "seed", 1}};
  PlannerConfig c = cfg;
  c.gripper.motion = wsg50_robot.gripper.motion;
  c.gripper.finger_mass_kg = wsg50_robot.gripper.finger_mass_kg;
  const double wsg = c.gripper.close_window_s();
  for (double t : {0.0035, 0.010, 0.025, 0.040, wsg}) {
    char label[48];
    std::snprintf(label, sizeof label, t == wsg ? "%.0f ms (WSG 50)" : "%.1f ms", 1e3 * t);
    g.grippers.push_back({label, t});
  }
  return g;
}

RobotDescription cell_robot(const std::string& robot, const ArmColumn& arm, const GripperRow& gripper,
                            const PlannerConfig& cfg) {
  RobotDescription r = load_robot(robot, arm.profile);
  r.profile.name = arm.label;
  r.profile.acceleration_rad_s2 *= arm.accel_scale;
  r.gripper.motion = motion_for_closing(cfg, gripper.closing_s);
  return r;
}

std::vector<Cell> compute_map(const std::string& robot, const Grid& grid, const PlannerConfig& cfg,
                              const planner::EnvelopeOptions& options) {
  std::vector<Cell> cells;
  for (int a = 0; a < static_cast<int>(grid.arms.size()); ++a)
    for (int g = 0; g < static_cast<int>(grid.grippers.size()); ++g) {
      planner::Planner pl(cell_robot(robot, grid.arms[a], grid.grippers[g], cfg), cfg);
      Cell cell{a, g, {}};
      for (int b = 1; b <= grid.max_balls; ++b)
        cell.patterns.push_back(planner::search_pattern(pl, b, options));
      cells.push_back(std::move(cell));
    }
  return cells;
}

std::string short_limit(const std::string& why) {
  static const std::pair<const char*, const char*> kinds[] = {
      {"acceleration", "accel"}, {"velocity", "speed"},   {"speed", "speed"},
      {"torque", "torque"},      {"position", "range"},   {"apart", "spacing"},
      {"ball catch", "box"},     {"ball release", "box"}, {"floor", "floor"}};
  std::string kind;
  std::size_t at = std::string::npos;
  for (const auto& [k, s] : kinds) {
    const std::size_t p = why.find(k);
    if (p != std::string::npos && p < at) {
      at = p;
      kind = s;
    }
  }
  if (kind.empty()) return why.substr(0, 12);
  const std::size_t j = why.find("joint ", at);
  return j == std::string::npos ? kind : kind + " j" + why.substr(j + 6, 1);
}

cv::Mat draw_map(const std::string& title, const Grid& grid, const std::vector<Cell>& cells) {
  const int cw = 150, ch = 54, left = 130, top = 70, gap = 40;
  const int na = static_cast<int>(grid.arms.size()), ng = static_cast<int>(grid.grippers.size());
  const int pw = left + na * cw, ph = top + ng * ch + 30;
  const int cols = std::min(2, grid.max_balls), rows = (grid.max_balls + cols - 1) / cols;
  cv::Mat img(60 + rows * (ph + gap), cols * (pw + gap), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {20, 36}, font, 0.8, {0, 0, 0}, 2, cv::LINE_AA);
  double top_apex = 0;
  for (const auto& c : cells)
    for (const auto& e : c.patterns)
      if (e.exists) top_apex = std::max(top_apex, e.apex_m);
  for (int b = 1; b <= grid.max_balls; ++b) {
    const int ox = ((b - 1) % cols) * (pw + gap) + 10, oy = 60 + ((b - 1) / cols) * (ph + gap);
    cv::putText(img, std::to_string(b) + (b > 1 ? " balls" : " ball") + ": highest apex, binding limit",
                {ox, oy + 24}, font, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
    for (int a = 0; a < na; ++a)
      cv::putText(img, grid.arms[a].label, {ox + left + a * cw + 6, oy + top - 10}, font, 0.45, {0, 0, 0}, 1,
                  cv::LINE_AA);
    for (int g = 0; g < ng; ++g)
      cv::putText(img, grid.grippers[g].label, {ox + 4, oy + top + g * ch + ch / 2 + 5}, font, 0.42,
                  {0, 0, 0}, 1, cv::LINE_AA);
    for (const auto& c : cells) {
      const EnvelopeEntry& e = c.patterns.at(b - 1);
      const cv::Rect r(ox + left + c.arm * cw, oy + top + c.gripper * ch, cw - 2, ch - 2);
      cv::Scalar colour(200, 200, 200);  // none: grey
      if (e.exists) {                    // pale yellow (low) to deep blue (the map's highest), BGR
        const double f = top_apex > 0 ? std::clamp(e.apex_m / top_apex, 0.0, 1.0) : 0;
        colour = cv::Scalar(120 + 110 * f, 230 - 150 * f, 250 - 210 * f);
      }
      cv::rectangle(img, r, colour, cv::FILLED);
      const cv::Scalar ink =
          e.exists && e.apex_m > 0.6 * top_apex ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0);
      char line[32];
      std::snprintf(line, sizeof line, e.exists ? "%.2f m" : "none", e.apex_m);
      cv::putText(img, line, {r.x + 6, r.y + 22}, font, 0.55, ink, 1, cv::LINE_AA);
      cv::putText(img, short_limit(e.exists ? e.binding : e.blocked_by), {r.x + 6, r.y + 44}, font, 0.45, ink,
                  1, cv::LINE_AA);
    }
    cv::putText(img, "rows: gripper closing time (open to ball); columns: arm limits", {ox, oy + ph - 4},
                font, 0.42, {80, 80, 80}, 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace juggler::feasibility_map
