#include <gtest/gtest.h>

#include <cmath>

#include "daemon/common/robot_kdl.hpp"
#include "daemon/planner/ballistics.hpp"

using namespace juggler::planner;
using juggler::kGravity;

TEST(Ballistics, SeedEquationOneSameHeight) {
  // seed eq. (1): T = sqrt(2h/g) each way, v_throw = ((dx)/2T, (dy)/2T, gT), v_catch z = -gT
  const Eigen::Vector3d pt(0.5, 0.1, 1.0), pc(0.6, 0.05, 1.0);
  for (double h : {0.2, 0.75, 2.0}) {
    const auto s = throw_for_apex(pt, pc, h);
    const double T = std::sqrt(2 * h / kGravity);
    EXPECT_NEAR(s.flight_time_s, 2 * T, 1e-12);
    EXPECT_NEAR(s.v_throw.x(), (pc.x() - pt.x()) / (2 * T), 1e-12);
    EXPECT_NEAR(s.v_throw.y(), (pc.y() - pt.y()) / (2 * T), 1e-12);
    EXPECT_NEAR(s.v_throw.z(), kGravity * T, 1e-12);
    EXPECT_NEAR(s.v_catch.z(), -kGravity * T, 1e-12);
    EXPECT_NEAR(s.v_catch.x(), s.v_throw.x(), 1e-15);
  }
}

TEST(Ballistics, DifferentHeightsLandOnTheCatchPoint) {
  const Eigen::Vector3d pt(0.5, 0.0, 0.9), pc(0.4, 0.1, 1.1);
  const double h = 0.6;
  const auto s = throw_for_apex(pt, pc, h);
  const BallFlight f{pt, s.v_throw, 2.0};
  EXPECT_NEAR((f.position(2.0 + s.flight_time_s) - pc).norm(), 0, 1e-12);
  EXPECT_NEAR(f.apex_z() - pt.z(), h, 1e-12);
  EXPECT_NEAR((f.velocity(2.0 + s.flight_time_s) - s.v_catch).norm(), 0, 1e-12);
  // closed form of the flight time: up sqrt(2h/g), down sqrt(2(h - dz)/g)
  EXPECT_NEAR(s.flight_time_s, std::sqrt(2 * h / kGravity) + std::sqrt(2 * (h - 0.2) / kGravity), 1e-12);
  EXPECT_NEAR(apex_for_flight_time(s.flight_time_s, 0.2), h, 1e-9);
  const auto s2 = throw_for_flight_time(pt, pc, s.flight_time_s);
  EXPECT_NEAR((s2.v_throw - s.v_throw).norm(), 0, 1e-12);
}

TEST(Ballistics, RejectsImpossibleThrows) {
  EXPECT_THROW(throw_for_apex({0, 0, 1}, {0, 0, 1.5}, 0.3), std::invalid_argument);  // catch above apex
  EXPECT_THROW(throw_for_apex({0, 0, 1}, {0, 0, 1}, -1), std::invalid_argument);
  EXPECT_THROW(throw_for_flight_time({0, 0, 1}, {0, 0, 1}, 0), std::invalid_argument);
  EXPECT_THROW(throw_for_flight_time({0, 0, NAN}, {0, 0, 1}, 1), std::invalid_argument);
}

TEST(Ballistics, PredictionFromAMeasuredState) {
  // a ball measured mid-flight predicts the same parabola as its release state
  const BallFlight release{{0.5, 0, 1.0}, {0.05, -0.02, 3.0}, 10.0};
  const double tm = 10.2;
  const BallFlight measured{release.position(tm), release.velocity(tm), tm};
  for (double t = 10.0; t < 10.7; t += 0.05)
    EXPECT_NEAR((measured.position(t) - release.position(t)).norm(), 0, 1e-12);
  const double dt = time_to_descend_to(release, 1.0);
  EXPECT_NEAR(dt, 2 * 3.0 / kGravity, 1e-12);
  EXPECT_LT(time_to_descend_to(release, 5.0), 0);  // never that high
}

TEST(Ballistics, SeparationOfTwoFlights) {
  const BallFlight a{{0, 0, 1}, {0, 0, 3}, 0}, b{{0.1, 0, 1}, {0, 0, 3}, 0};
  EXPECT_NEAR(min_distance(a, b, 0, 0.5, 1e-3), 0.1, 1e-12);
  const BallFlight c{{0, 0, 1}, {0, 0, 3}, 0.2};  // same parabola, 0.2 s later
  double at = 0;
  const double d = min_distance(a, c, 0.2, 0.6, 1e-3, &at);
  EXPECT_LT(d, 0.01);  // they meet on the way (one rises, one falls)
}

TEST(Ballistics, BallStateChecks) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  EXPECT_EQ(check_ball_state({0, 0, 1}, {0, 0, 1}, 1.0, 1.0, 0.005, 0.2, 15, o, 4), "");
  EXPECT_NE(check_ball_state({0, 0, NAN}, {0, 0, 1}, 1.0, 1.0, 0.005, 0.2, 15, o, 4).find("non-finite"),
            std::string::npos);
  EXPECT_NE(check_ball_state({0, 0, 1}, {0, 0, 1}, 1.1, 1.0, 0.005, 0.2, 15, o, 4).find("future"),
            std::string::npos);
  EXPECT_NE(check_ball_state({0, 0, 1}, {0, 0, 1}, 0.5, 1.0, 0.005, 0.2, 15, o, 4).find("old"),
            std::string::npos);
  EXPECT_NE(check_ball_state({0, 0, 1}, {0, 0, 40}, 1.0, 1.0, 0.005, 0.2, 15, o, 4).find("impossible"),
            std::string::npos);
  EXPECT_NE(check_ball_state({9, 0, 1}, {0, 0, 1}, 1.0, 1.0, 0.005, 0.2, 15, o, 4).find("workspace"),
            std::string::npos);
}
