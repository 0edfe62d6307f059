#include "daemon/controller/stop_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace juggler::controller {
namespace {

// Quintic coefficients from (q0, v0, a0) at 0 to (q1, 0, 0) at T.
void quintic(double q0, double v0, double a0, double q1, double T, double* c) {
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T, h = q1 - q0;
  c[0] = q0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = (20 * h - 12 * v0 * T - 3 * a0 * T2) / (2 * T3);
  c[4] = (-30 * h + 16 * v0 * T + 3 * a0 * T2) / (2 * T4);
  c[5] = (12 * h - 6 * v0 * T - a0 * T2) / (2 * T5);
}

}  // namespace

void StopTrajectory::plan(std::int64_t start_utime, const JointSample& from, const JointVector& accel_limit,
                          double fraction, double min_duration_s, const JointVector& lower,
                          const JointVector& upper) {
  start_utime_ = start_utime;
  // Start from the time a constant deceleration of the budget would need, then lengthen until the quintic's
  // peak acceleration fits (sampled). A short stop also sheds a large initial acceleration quickly; the
  // rest position is where a linear deceleration from qd would end.
  double T = min_duration_s;
  for (int j = 0; j < kNumJoints; ++j) {
    const double a = std::max(1e-6, accel_limit(j) * fraction);
    T = std::max(T, 1.9 * std::abs(from.qd(j)) / a);
  }
  for (int iter = 0; iter < 30; ++iter) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double q1 = std::clamp(from.q(j) + 0.5 * from.qd(j) * T, lower(j), upper(j));
      quintic(from.q(j), from.qd(j), from.qdd(j), q1, T, &c_(j, 0));
      final_(j) = q1;
    }
    duration_s_ = T;
    double worst = 0;
    for (int k = 0; k <= 64; ++k) {
      const double t = T * k / 64.0;
      for (int j = 0; j < kNumJoints; ++j) {
        const double acc =
            2 * c_(j, 2) + 6 * c_(j, 3) * t + 12 * c_(j, 4) * t * t + 20 * c_(j, 5) * t * t * t;
        worst = std::max(worst, std::abs(acc) / std::max(1e-6, accel_limit(j)));
      }
    }
    const double initial = from.qdd.cwiseAbs().cwiseQuotient(accel_limit).maxCoeff();  // cannot do better
    if (worst <= std::max(fraction, initial) * 1.0001) break;
    T *= 1.2;
  }
}

JointSample StopTrajectory::sample(std::int64_t utime) const {
  JointSample s;
  const double t = std::clamp((utime - start_utime_) * 1e-6, 0.0, duration_s_);
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  for (int j = 0; j < kNumJoints; ++j) {
    const double* c = &c_(j, 0);
    s.q(j) = c[0] + c[1] * t + c[2] * t2 + c[3] * t3 + c[4] * t4 + c[5] * t5;
    s.qd(j) = c[1] + 2 * c[2] * t + 3 * c[3] * t2 + 4 * c[4] * t3 + 5 * c[5] * t4;
    s.qdd(j) = 2 * c[2] + 6 * c[3] * t + 12 * c[4] * t2 + 20 * c[5] * t3;
    s.qddd(j) = 6 * c[3] + 24 * c[4] * t + 60 * c[5] * t2;
  }
  return s;
}

}  // namespace juggler::controller
