#include "daemon/planner/ballistics.hpp"

#include <cmath>
#include <stdexcept>

#include "daemon/common/robot_kdl.hpp"  // kGravity

namespace juggler::planner {

Eigen::Vector3d BallFlight::position(double t) const {
  const double dt = t - t0_s;
  return p0 + v0 * dt + Eigen::Vector3d(0, 0, -0.5 * kGravity * dt * dt);
}

Eigen::Vector3d BallFlight::velocity(double t) const {
  return v0 + Eigen::Vector3d(0, 0, -kGravity * (t - t0_s));
}

double BallFlight::apex_z() const {
  if (v0.z() <= 0) return p0.z();
  return p0.z() + v0.z() * v0.z() / (2 * kGravity);
}

double flight_time_for_apex(double h, double dz) {
  if (!(h > 0) || !std::isfinite(h))
    throw std::invalid_argument("ballistics: apex height must be > 0, got " + std::to_string(h));
  if (!(dz < h))
    throw std::invalid_argument("ballistics: catch point (dz " + std::to_string(dz) +
                                " m) not below the apex (" + std::to_string(h) + " m)");
  return std::sqrt(2 * h / kGravity) + std::sqrt(2 * (h - dz) / kGravity);
}

double apex_for_flight_time(double T, double dz) {
  if (!(T > 0)) throw std::invalid_argument("ballistics: flight time must be > 0");
  const double vz = (dz + 0.5 * kGravity * T * T) / T;
  return vz > 0 ? vz * vz / (2 * kGravity) : 0.0;
}

ThrowSolution throw_for_flight_time(const Eigen::Vector3d& pt, const Eigen::Vector3d& pc, double T) {
  if (!(T > 0) || !std::isfinite(T))
    throw std::invalid_argument("ballistics: flight time must be > 0, got " + std::to_string(T));
  if (!pt.allFinite() || !pc.allFinite())
    throw std::invalid_argument("ballistics: throw/catch point not finite");
  ThrowSolution s;
  s.flight_time_s = T;
  const Eigen::Vector3d d = pc - pt;
  s.v_throw = Eigen::Vector3d(d.x() / T, d.y() / T, (d.z() + 0.5 * kGravity * T * T) / T);
  s.v_catch = Eigen::Vector3d(s.v_throw.x(), s.v_throw.y(), s.v_throw.z() - kGravity * T);
  s.apex_above_throw_m = s.v_throw.z() > 0 ? s.v_throw.z() * s.v_throw.z() / (2 * kGravity) : 0.0;
  return s;
}

ThrowSolution throw_for_apex(const Eigen::Vector3d& pt, const Eigen::Vector3d& pc, double h) {
  const double T = flight_time_for_apex(h, pc.z() - pt.z());
  auto s = throw_for_flight_time(pt, pc, T);
  s.apex_above_throw_m = h;
  return s;
}

double time_to_descend_to(const BallFlight& f, double z) {
  // z = p0z + v0z t - g t^2 / 2  ->  larger root
  const double a = -0.5 * kGravity, b = f.v0.z(), c = f.p0.z() - z;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return -1;
  const double r = (-b - std::sqrt(disc)) / (2 * a);  // a < 0: this is the larger root
  return r;
}

double min_distance(const BallFlight& a, const BallFlight& b, double t0, double t1, double dt, double* at) {
  double best = INFINITY;
  for (double t = t0; t <= t1 + 1e-12; t += dt) {
    const double d = (a.position(t) - b.position(t)).norm();
    if (d < best) {
      best = d;
      if (at) *at = t;
    }
  }
  return best;
}

std::string check_ball_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double t_meas, double now,
                             double max_future, double max_age, double max_speed,
                             const Eigen::Vector3d& origin, double radius) {
  if (!p.allFinite() || !v.allFinite() || !std::isfinite(t_meas)) return "non-finite ball state";
  if (t_meas > now + max_future)
    return "ball state from the future (" + std::to_string(t_meas - now) + " s ahead)";
  if (t_meas < now - max_age) return "ball state too old (" + std::to_string(now - t_meas) + " s)";
  if (v.norm() > max_speed)
    return "ball speed " + std::to_string(v.norm()) + " m/s is impossible (max " + std::to_string(max_speed) +
           ")";
  if ((p - origin).norm() > radius)
    return "ball position outside the workspace (" + std::to_string((p - origin).norm()) +
           " m from the base)";
  return "";
}

}  // namespace juggler::planner
