#include "daemon/controller/safety.hpp"

#include <cmath>

namespace juggler::controller {

bool status_is_stale(std::int64_t now_wall_us, std::int64_t last_status_wall_us, std::int64_t timeout_us) {
  return now_wall_us - last_status_wall_us > timeout_us;
}

bool plan_is_stale(std::int64_t now_utime, std::int64_t last_plan_utime, std::int64_t stale_us) {
  return stale_us > 0 && now_utime - last_plan_utime > stale_us;
}

SafetyViolation find_non_finite(const JointVector& v) {
  SafetyViolation out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(v(i))) {
      out.joint = i;
      out.value = v(i);
      return out;
    }
  }
  return out;
}

SafetyViolation clamp_position_to_range(JointVector& q, const JointVector& lower, const JointVector& upper,
                                        double margin_rad) {
  SafetyViolation out;
  for (int i = 0; i < kNumJoints; ++i) {
    const double lo = lower(i) + margin_rad, hi = upper(i) - margin_rad;
    const double c = q(i) < lo ? lo : (q(i) > hi ? hi : q(i));
    if (c != q(i) && out.joint < 0) {
      out.joint = i;
      out.value = q(i);
      out.limit = c;
    }
    q(i) = c;
  }
  return out;
}

SafetyViolation check_speed(const JointVector& qd, const JointVector& limit, double tolerance) {
  SafetyViolation out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (std::abs(qd(i)) > limit(i) * (1 + tolerance)) {
      out.joint = i;
      out.value = qd(i);
      out.limit = limit(i);
      return out;
    }
  }
  return out;
}

SafetyViolation clamp_torque(JointVector& tau, const JointVector& limit) {
  SafetyViolation out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (std::abs(tau(i)) > limit(i)) {
      if (out.joint < 0) {
        out.joint = i;
        out.value = tau(i);
        out.limit = limit(i);
      }
      tau(i) = std::copysign(limit(i), tau(i));
    }
  }
  return out;
}

}  // namespace juggler::controller
