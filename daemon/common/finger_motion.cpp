#include "daemon/common/finger_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace juggler {

namespace {

// Time [s] and rate [mm/s] of a path from rest over `mm` with speed and acceleration limits (no braking).
double trapezoid_time(double mm, double v, double a) {
  if (mm <= 0) return 0;
  const double s_acc = v * v / (2 * a);
  return mm <= s_acc ? std::sqrt(2 * mm / a) : v / a + (mm - s_acc) / v;
}

struct Arrival {
  double t_s = std::numeric_limits<double>::infinity();
  double rate_mm_s = 0;
};

// The servo on a free finger pair (each finger `mass`), integrated at 10 us until the opening reaches
// `to_mm`.
Arrival integrate(const FingerMotion& m, double from_mm, double to_mm, double target_mm, double force_n,
                  double mass) {
  constexpr double kDt = 1e-5, kHorizon = 2.0, kReachMm = 0.5;
  const double dir = target_mm >= from_mm ? 1.0 : -1.0;
  const double goal_mm = std::abs(to_mm - target_mm) < kReachMm ? target_mm - dir * kReachMm : to_mm;
  FingerPath path;
  path.half_m = 0.5e-3 * from_mm;
  double h = path.half_m, v = 0;
  for (double t = 0; t < kHorizon; t += kDt) {
    if (dir * (2e3 * h - goal_mm) >= 0) return {t, 2e3 * v};
    path.step(m, 0.5e-3 * target_mm, m.speed_mm_s, kDt);
    v += path.force(m, h, v, force_n) / mass * kDt;  // semi-implicit Euler, as MuJoCo's
    h += v * kDt;
  }
  return {};
}

}  // namespace

double FingerMotion::travel_time_s(double from_mm, double to_mm, double target_mm, double force_n,
                                   double finger_mass_kg) const {
  if (reference == FingerReference::kTrapezoid)
    return trapezoid_time(std::abs(to_mm - from_mm), speed_mm_s, accel_mm_s2);
  return integrate(*this, from_mm, to_mm, target_mm, force_n, finger_mass_kg).t_s;
}

double FingerMotion::speed_at_mm_s(double from_mm, double to_mm, double target_mm, double force_n,
                                   double finger_mass_kg) const {
  if (reference == FingerReference::kTrapezoid)
    return std::min(speed_mm_s, std::sqrt(2 * accel_mm_s2 * std::max(0.0, std::abs(to_mm - from_mm))));
  return std::abs(integrate(*this, from_mm, to_mm, target_mm, force_n, finger_mass_kg).rate_mm_s);
}

void FingerPath::step(const FingerMotion& m, double target_half_m, double speed_mm_s, double dt_s) {
  if (m.reference == FingerReference::kStep) {
    half_m = target_half_m;
    vel_mps = 0;
    moving = false;
    return;
  }
  const double vmax = 0.5e-3 * std::min(speed_mm_s, m.speed_mm_s);
  const double amax = 0.5e-3 * m.accel_mm_s2;
  const double err = target_half_m - half_m;
  const double v_des = std::copysign(std::min(vmax, std::sqrt(2 * amax * std::abs(err))), err);
  vel_mps += std::clamp(v_des - vel_mps, -amax * dt_s, amax * dt_s);
  half_m += vel_mps * dt_s;
  moving = true;
  if ((target_half_m - half_m) * err <= 0) {  // reached (or passed) the target
    half_m = target_half_m;
    vel_mps = 0;
    moving = false;
  }
}

double FingerPath::force(const FingerMotion& m, double h_m, double v_mps, double force_n) const {
  const double limit = moving && m.drive_force_n > 0 ? std::max(force_n, m.drive_force_n) : force_n;
  return std::clamp(m.kp_n_m * (half_m - h_m) + m.kd_ns_m * (vel_mps - v_mps), -limit, limit);
}

}  // namespace juggler
