#include "daemon/controller/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace juggler::controller {
namespace {

std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[kReasonLength];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

// Samples a segment densely (every 2 ms and at every knot) against ranges and profile limits.
std::string check_limits(const PreparedSegment& s, const ControllerConfig& c, const RobotDescription& robot) {
  const JointVector lo = robot.lower().array() + c.range_margin_rad,
                    hi = robot.upper().array() - c.range_margin_rad;
  const JointVector vmax = robot.profile.velocity_rad_s * (1 + c.limit_tolerance);
  const JointVector amax = robot.profile.acceleration_rad_s2 * (1 + c.limit_tolerance);
  std::vector<double> ts(s.spline.knots());
  for (double t = s.spline.t_begin(); t < s.spline.t_end(); t += 0.002) ts.push_back(t);
  ts.push_back(s.spline.t_end());
  for (double t : ts) {
    const auto x = s.spline.evaluate(t, 2);
    for (int j = 0; j < kNumJoints; ++j) {
      if (x.q(j) < lo(j) || x.q(j) > hi(j))
        return fmt("segment %.0f: joint %.0f position %.4f rad outside its range with margin at t=%.3f s",
                   static_cast<double>(s.segment_id), j + 1, x.q(j), t);
      if (std::abs(x.qd(j)) > vmax(j))
        return fmt("segment %.0f: joint %.0f speed %.3f rad/s beyond the profile's %.3f",
                   static_cast<double>(s.segment_id), j + 1, std::abs(x.qd(j)),
                   robot.profile.velocity_rad_s(j));
      if (std::abs(x.qdd(j)) > amax(j))
        return fmt("segment %.0f: joint %.0f acceleration %.3f rad/s^2 beyond the profile's %.3f",
                   static_cast<double>(s.segment_id), j + 1, std::abs(x.qdd(j)),
                   robot.profile.acceleration_rad_s2(j));
    }
  }
  return "";
}

}  // namespace

bool splice_continuous(const JointSample& a, const JointSample& b, const ControllerConfig& c, char* why,
                       int len) {
  const char* names[3] = {"position", "velocity", "acceleration"};
  const JointVector* av[3] = {&a.q, &a.qd, &a.qdd};
  const JointVector* bv[3] = {&b.q, &b.qd, &b.qdd};
  const double tol[3] = {c.splice_position_rad, c.splice_velocity_rad_s, c.splice_acceleration_rad_s2};
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double jump = (*bv[k])(j) - (*av[k])(j);
      if (!(std::abs(jump) <= tol[k])) {
        if (why)
          std::snprintf(why, len, "discontinuous splice: joint %d %s jumps by %.4g > %.4g", j + 1, names[k],
                        jump, tol[k]);
        return false;
      }
    }
  }
  return true;
}

std::string splice_mismatch(const JointSample& from, const JointSample& to, const ControllerConfig& config) {
  char buf[kReasonLength];
  return splice_continuous(from, to, config, buf, sizeof buf) ? std::string() : std::string(buf);
}

std::unique_ptr<PreparedPlan> prepare_plan(const PlanInput& in, const ControllerConfig& c,
                                           const RobotDescription& robot) {
  auto out = std::make_unique<PreparedPlan>();
  out->utime = in.utime;
  out->plan_id = in.plan_id;
  out->held_mass_kg = in.held_mass_kg;
  auto reject = [&](const std::string& why, RejectReason reason = RejectReason::kMalformed) {
    out->rejection = "plan " + std::to_string(in.plan_id) + ": " + why;
    out->reason = reason;
    out->segments.clear();
    out->events.clear();
    return std::move(out);
  };
  if (in.segments.empty()) return reject("no segments");
  if (in.segments.size() > kMaxSegmentsPerPlan)
    return reject(std::to_string(in.segments.size()) + " segments, at most " +
                  std::to_string(kMaxSegmentsPerPlan));
  if (in.events.size() > kMaxEventsPerPlan)
    return reject(std::to_string(in.events.size()) + " gripper events, at most " +
                  std::to_string(kMaxEventsPerPlan));
  if (!std::isfinite(in.held_mass_kg) || in.held_mass_kg < 0)
    return reject("held_mass_kg is not a finite mass >= 0");
  if (in.held_mass_kg > 0 && std::abs(in.held_mass_kg - c.held_mass_kg) > 1e-3)
    return reject(
        fmt("held_mass_kg %.4f differs from the controller's ball model %.4f (dynamics.held_mass_kg)",
            in.held_mass_kg, c.held_mass_kg));
  for (std::size_t i = 0; i < in.segments.size(); ++i) {
    const auto& s = in.segments[i];
    const std::string name = "segment " + std::to_string(s.segment_id) + ": ";
    if (s.control_points.size() > kMaxControlPoints)
      return reject(name + std::to_string(s.control_points.size()) + " control points, at most " +
                    std::to_string(kMaxControlPoints));
    const auto why = BSpline::validate(s.degree, s.knots, static_cast<int>(s.control_points.size()));
    if (!why.empty()) return reject(name + why);
    BSpline::ControlPoints P(s.control_points.size(), kNumJoints);
    for (std::size_t r = 0; r < s.control_points.size(); ++r)
      for (int j = 0; j < kNumJoints; ++j) {
        if (!std::isfinite(s.control_points[r][j]))
          return reject(name + "control point " + std::to_string(r) + " joint " + std::to_string(j + 1) +
                        " is not finite");
        P(r, j) = s.control_points[r][j];
      }
    PreparedSegment seg;
    seg.segment_id = s.segment_id;
    seg.start_utime = s.start_utime;
    seg.spline = BSpline(s.degree, s.knots, std::move(P));
    seg.begin_utime = s.start_utime + static_cast<std::int64_t>(std::llround(seg.spline.t_begin() * 1e6));
    seg.end_utime = s.start_utime + static_cast<std::int64_t>(std::llround(seg.spline.t_end() * 1e6));
    if (i > 0) {
      const auto& prev = out->segments.back();
      if (seg.segment_id <= prev.segment_id) return reject(name + "segment ids must increase");
      if (seg.begin_utime <= prev.begin_utime)
        return reject(name + "segments must start in increasing time order");
      if (seg.begin_utime > prev.end_utime + static_cast<std::int64_t>(c.period_us))
        return reject(name + "starts " + std::to_string((seg.begin_utime - prev.end_utime) / 1000.0) +
                      " ms after the previous segment ends (gap)");
      const auto m = splice_mismatch(prev.sample(seg.begin_utime), seg.sample(seg.begin_utime), c);
      if (!m.empty()) return reject(name + m);
    }
    const auto lim = check_limits(seg, c, robot);
    if (!lim.empty()) return reject(lim, RejectReason::kLimits);
    out->segments.push_back(std::move(seg));
  }
  for (std::size_t i = 0; i < in.events.size(); ++i) {
    auto e = in.events[i];
    const std::string name = "gripper event " + std::to_string(i) + ": ";
    const auto& g = robot.gripper;
    if (!std::isfinite(e.width_mm) || e.width_mm < g.stroke_min_mm || e.width_mm > g.stroke_max_mm)
      return reject(name + fmt("target width %.1f mm outside %.0f..%.0f", e.width_mm, g.stroke_min_mm,
                               g.stroke_max_mm));
    if (!std::isfinite(e.force_n) || e.force_n < g.force_min_n || e.force_n > g.force_max_n)
      return reject(name + fmt("force %.1f N outside %.0f..%.0f", e.force_n, g.force_min_n, g.force_max_n));
    e.holds_mass = e.close && in.held_mass_kg > 0;
    out->events.push_back(e);
  }
  std::stable_sort(out->events.begin(), out->events.end(),
                   [](const GripperEvent& a, const GripperEvent& b) { return a.utime < b.utime; });
  return out;
}

}  // namespace juggler::controller
