// The controller's safety functions: each a small named, real-time-safe check with its own test.
// All take fixed-size vectors and return what was wrong (joint index, value, limit); none allocate.
#pragma once

#include <cstdint>

#include "daemon/common/robot_description.hpp"

namespace juggler::controller {

//! What a check found: joint < 0 means all good.
struct SafetyViolation {
  int joint = -1;    //!< first offending joint, -1 when none
  double value = 0;  //!< offending value (before clamping)
  double limit = 0;  //!< limit it exceeded
  explicit operator bool() const { return joint >= 0; }
};

//! Stale status: true when the newest status is older than `timeout_us` on the wall clock.
bool status_is_stale(std::int64_t now_wall_us, std::int64_t last_status_wall_us, std::int64_t timeout_us);

//! Stale plan: true when no plan was accepted for `stale_us` of robot time (stale_us <= 0: never).
bool plan_is_stale(std::int64_t now_utime, std::int64_t last_plan_utime, std::int64_t stale_us);

//! Non-finite values: the first joint whose value is NaN or infinite.
SafetyViolation find_non_finite(const JointVector& v);

//! Joint ranges: clamps q into [lower + margin, upper - margin]; reports the first joint clamped.
SafetyViolation clamp_position_to_range(JointVector& q, const JointVector& lower, const JointVector& upper,
                                        double margin_rad);

//! Speed: the first joint with |qd| > limit * (1 + tolerance).
SafetyViolation check_speed(const JointVector& qd, const JointVector& limit, double tolerance);

//! Torque: clamps |tau| to the limit; reports the first joint clamped.
SafetyViolation clamp_torque(JointVector& tau, const JointVector& limit);

}  // namespace juggler::controller
