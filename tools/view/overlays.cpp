#include "tools/view/overlays.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/planner/ballistics.hpp"

namespace juggler::view {

const std::vector<ToggleKey>& toggle_keys() {
  static const std::vector<ToggleKey> keys = {
      {'P', "planned hand path", &OverlayToggles::hand_path},
      {'F', "ball flights, planned catch", &OverlayToggles::flights},
      {'M', "catch / release / drop markers", &OverlayToggles::markers},
      {'E', "estimates (BALL_STATE)", &OverlayToggles::estimates},
      {'L', "joint limit margins", &OverlayToggles::margins},
      {'H', "this list", &OverlayToggles::help},
  };
  return keys;
}

void key_help(const OverlayToggles& on, const std::vector<std::pair<std::string, std::string>>& extra,
              std::string* keys, std::string* what) {
  keys->clear();
  what->clear();
  for (const auto& k : toggle_keys()) {
    *keys += std::string(1, k.key) + "\n";
    *what += std::string(k.name) + (on.*(k.enabled) ? "  [on]" : "  [off]") + "\n";
  }
  for (const auto& [k, w] : extra) {
    *keys += k + "\n";
    *what += w + "\n";
  }
  if (!keys->empty()) keys->pop_back();
  if (!what->empty()) what->pop_back();
}

std::vector<Eigen::Vector3d> predicted_flight(const BallView& ball, double stop_z, double horizon_s,
                                              double dt_s) {
  std::vector<Eigen::Vector3d> out;
  if (!(dt_s > 0) || !ball.p.allFinite() || !ball.v.allFinite()) return out;
  planner::BallFlight f;
  f.p0 = ball.p;
  f.v0 = ball.v;
  out.push_back(f.p0);
  for (double t = dt_s; t <= horizon_s + 1e-9; t += dt_s) {
    Eigen::Vector3d p = f.position(t);
    if (p.z() < stop_z && f.velocity(t).z() < 0) {
      // the last point on stop_z, between the previous sample and this one
      const Eigen::Vector3d& q = out.back();
      const double a = (q.z() - stop_z) / std::max(1e-12, q.z() - p.z());
      out.push_back(q + std::clamp(a, 0.0, 1.0) * (p - q));
      break;
    }
    out.push_back(p);
  }
  return out;
}

std::array<JointMargins, kNumJoints> joint_margins(const ViewState& s, const RobotDescription& robot) {
  std::array<JointMargins, kNumJoints> m{};
  if (!s.has_arm) return m;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto& J = robot.joints[static_cast<size_t>(j)];
    const double half = 0.5 * (J.upper_rad - J.lower_rad);
    auto unit = [](double x) { return std::clamp(x, 0.0, 1.0); };
    m[static_cast<size_t>(j)].position =
        half > 0 ? unit(std::min(s.q[j] - J.lower_rad, J.upper_rad - s.q[j]) / half) : 0;
    const double vmax = robot.profile.velocity_rad_s[j], tmax = robot.profile.torque_nm[j];
    m[static_cast<size_t>(j)].velocity = vmax > 0 ? unit(1 - std::abs(s.qd[j]) / vmax) : 0;
    m[static_cast<size_t>(j)].torque = tmax > 0 ? unit(1 - std::abs(s.tau[j]) / tmax) : 0;
  }
  return m;
}

OverlayBuilder::OverlayBuilder(const RobotDescription& robot, OverlayParams params)
    : robot_(robot), params_(params), kin_(robot) {}

std::vector<std::pair<std::int64_t, Eigen::Vector3d>> OverlayBuilder::hand_path(const ViewState& s,
                                                                                std::int64_t from,
                                                                                std::int64_t to) {
  std::vector<std::pair<std::int64_t, Eigen::Vector3d>> out;
  const auto step = static_cast<std::int64_t>(std::llround(params_.path_dt_s * 1e6));
  if (step <= 0) return out;
  JointVector q;
  for (std::int64_t u = from; u <= to; u += step)
    if (s.planned_q(u, &q)) out.emplace_back(u, kin_.grasp_pose(q).translation());
  return out;
}

namespace {

constexpr double kAtHand_m = 0.05;        // [m] a ball this near the grasp point is in the hand's care
constexpr double kThroughCatch_m = 0.15;  // [m] a flight passing this near the planned catch point is caught

void add_polyline(std::vector<Primitive>& out, const std::vector<Eigen::Vector3d>& pts, double radius,
                  const std::array<float, 4>& rgba) {
  for (size_t i = 1; i < pts.size(); ++i) {
    if ((pts[i] - pts[i - 1]).norm() < 1e-6) continue;
    out.push_back({Primitive::Shape::kSegment, pts[i - 1], pts[i], radius, rgba});
  }
}

std::array<float, 4> faded(std::array<float, 4> c, double age_s, double life_s) {
  c[3] *= static_cast<float>(std::clamp(1 - age_s / life_s, 0.15, 1.0));
  return c;
}

}  // namespace

std::vector<Primitive> OverlayBuilder::build(const ViewState& s, const OverlayToggles& on) {
  std::vector<Primitive> out;
  const std::int64_t now = s.utime;
  if (on.hand_path && now >= 0 && !s.plan.empty()) {
    const auto path = hand_path(s, now - static_cast<std::int64_t>(params_.path_before_s * 1e6),
                                now + static_cast<std::int64_t>(params_.path_after_s * 1e6));
    std::vector<Eigen::Vector3d> behind, ahead;
    for (const auto& [u, p] : path) (u <= now ? behind : ahead).push_back(p);
    if (!behind.empty() && !ahead.empty()) ahead.insert(ahead.begin(), behind.back());  // joined at now
    add_polyline(out, behind, 0.003, colors::kPathBehind);
    add_polyline(out, ahead, 0.004, colors::kPathAhead);
  }
  const BallSet& drawn = s.drawn_balls();
  if (on.flights) {
    const bool catch_ahead = s.has_catch && s.next_catch.utime >= now;
    // a ball at the hand is being caught or thrown: its free flight would end at the floor, not where it goes
    const Eigen::Vector3d hand = kin_.grasp_pose(s.q).translation();
    for (const auto& b : drawn.balls) {
      if (!b.in_flight || (s.has_arm && (b.p - hand).norm() < kAtHand_m)) continue;
      auto flight =
          predicted_flight(b, params_.floor_z + b.radius_m, params_.flight_horizon_s, params_.flight_dt_s);
      if (catch_ahead) {  // the ball coming down through the planned catch point ends there
        auto to_catch =
            predicted_flight(b, s.next_catch.p.z(), params_.flight_horizon_s, params_.flight_dt_s);
        if (to_catch.size() > 1 && (to_catch.back() - s.next_catch.p).norm() < kThroughCatch_m)
          flight = std::move(to_catch);
      }
      add_polyline(out, flight, 0.002, colors::kFlight);
    }
    if (catch_ahead)
      out.push_back({Primitive::Shape::kSphere, s.next_catch.p, s.next_catch.p, 0.03, colors::kCatchPoint});
  }
  if (on.markers)
    for (const auto& m : s.markers) {
      const double age_s = 1e-6 * static_cast<double>(now - m.utime);
      if (now >= 0 && (age_s > params_.marker_life_s || age_s < -0.01)) continue;
      const auto& c = m.kind == EventMarker::Kind::kCatch     ? colors::kCatch
                      : m.kind == EventMarker::Kind::kRelease ? colors::kRelease
                                                              : colors::kDrop;
      out.push_back({Primitive::Shape::kSphere, m.p, m.p, 0.028, faded(c, age_s, params_.marker_life_s)});
    }
  if (on.estimates && &drawn != &s.estimates)
    for (const auto& b : s.estimates.balls)
      out.push_back({Primitive::Shape::kSphere, b.p, b.p, b.radius_m * 1.3, colors::kEstimate});
  return out;
}

}  // namespace juggler::view
