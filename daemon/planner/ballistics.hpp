// Ballistics of a ball in free flight (no drag), z up, gravity kGravity along -z: the seed's equation (1)
// generalised to throw and catch points at different heights and lateral offsets. Pure math, no LCM.
#pragma once

#include <Eigen/Core>
#include <string>

#include "daemon/common/physics.hpp"

namespace juggler::planner {

//! A ball in free flight: position and velocity at time t_s (robot clock, seconds).
struct BallFlight {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  //!< [m] position at t0_s, world
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();  //!< [m/s] velocity at t0_s
  double t0_s = 0;                               //!< [s]
  Eigen::Vector3d position(double t_s) const;    //!< [m] at t_s
  Eigen::Vector3d velocity(double t_s) const;    //!< [m/s] at t_s
  double apex_z() const;                         //!< [m] highest z of the parabola (p0.z if falling)
};

//! The throw that carries a ball from p_throw to p_catch: velocities at both points and the flight time.
struct ThrowSolution {
  Eigen::Vector3d v_throw = Eigen::Vector3d::Zero();  //!< [m/s] ball velocity leaving p_throw
  Eigen::Vector3d v_catch = Eigen::Vector3d::Zero();  //!< [m/s] ball velocity arriving at p_catch
  double flight_time_s = 0;                           //!< [s] from p_throw to p_catch
  double apex_above_throw_m = 0;                      //!< [m]
};

//! Throw reaching `apex_above_throw_m` above p_throw and falling to p_catch (must be below the apex).
//! Seed eq. (1) when p_catch.z == p_throw.z. Throws std::invalid_argument naming the bad input.
ThrowSolution throw_for_apex(const Eigen::Vector3d& p_throw, const Eigen::Vector3d& p_catch,
                             double apex_above_throw_m);

//! Throw from p_throw to p_catch in exactly `flight_time_s` (> 0).
ThrowSolution throw_for_flight_time(const Eigen::Vector3d& p_throw, const Eigen::Vector3d& p_catch,
                                    double flight_time_s);

//! Time [s] after f.t0_s at which the ball's z reaches `z_m` on the way down; negative if it never does.
double time_to_descend_to(const BallFlight& f, double z_m);

//! Flight time [s] of a throw with apex `h_m` above the throw point landing `dz_m` higher (dz < h).
double flight_time_for_apex(double h_m, double dz_m);

//! Apex [m] above the throw point of a flight of `flight_time_s` landing `dz_m` higher.
double apex_for_flight_time(double flight_time_s, double dz_m);

//! Closest distance [m] of two flights over [t_begin_s, t_end_s], sampled every dt_s (and the time of it).
double min_distance(const BallFlight& a, const BallFlight& b, double t_begin_s, double t_end_s, double dt_s,
                    double* at_time_s = nullptr);

//! Empty when a measured ball state is plausible: finite, not from the future beyond `max_future_s`, not
//! older than `max_age_s`, speed below `max_speed_mps`, inside `workspace_radius_m` of `origin`; else the
//! reason.
std::string check_ball_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double t_meas_s,
                             double now_s, double max_future_s, double max_age_s, double max_speed_mps,
                             const Eigen::Vector3d& origin, double workspace_radius_m);

}  // namespace juggler::planner
