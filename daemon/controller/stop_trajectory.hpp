// Smooth stop: per joint a quintic from the current (q, qd, qdd) to rest (qd = qdd = 0), within a fraction of
// the profile's acceleration limits. Used when the plan runs out, goes stale or is dropped by a fault.
#pragma once

#include <cmath>

#include "daemon/common/bspline.hpp"

namespace juggler::controller {

//! A fixed-size quintic stop trajectory; computing and sampling it never allocate.
class StopTrajectory {
 public:
  //! Plans a stop from `from` at robot time `start_utime` [us] using at most accel_limit * fraction.
  void plan(std::int64_t start_utime, const JointSample& from, const JointVector& accel_limit_rad_s2,
            double fraction, double min_duration_s, const JointVector& lower, const JointVector& upper);
  //! Samples q, qd, qdd at `utime` (clamped to the stop's interval).
  JointSample sample(std::int64_t utime) const;
  //! True once `utime` is at or past the end (the arm is at rest at final()).
  bool done(std::int64_t utime) const { return utime >= end_utime(); }
  std::int64_t end_utime() const {
    return start_utime_ + static_cast<std::int64_t>(std::ceil(duration_s_ * 1e6));
  }
  double duration_s() const { return duration_s_; }
  const JointVector& final() const { return final_; }  //!< [rad] rest position

 private:
  std::int64_t start_utime_ = 0;
  double duration_s_ = 0;
  Eigen::Matrix<double, kNumJoints, 6, Eigen::RowMajor> c_ =
      Eigen::Matrix<double, kNumJoints, 6, Eigen::RowMajor>::Zero();  //!< polynomial coefficients per joint
  JointVector final_ = JointVector::Zero();
};

}  // namespace juggler::controller
