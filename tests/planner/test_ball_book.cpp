// The planner's ball book: states checked and counted, the next ball to catch, the ball in the hand, a
// measured flight combined with the thrown one, and when a state is good enough to plan from.
#include <gtest/gtest.h>

#include "daemon/planner/ball_book.hpp"

using namespace juggler::planner;

namespace {

const BallBook::HandAt kHandAtOrigin = [](double, Eigen::Vector3d* g, Eigen::Vector3d* a) {
  *g = Eigen::Vector3d::Zero();
  *a = Eigen::Vector3d::UnitX();
};

BallObservation flying(int id, double t_s, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                       const Matrix6d& P = Matrix6d::Zero()) {
  BallObservation b;
  b.id = id;
  b.utime = static_cast<int64_t>(std::llround(t_s * 1e6));
  b.p = p;
  b.v = v;
  b.P = P;
  b.in_flight = true;
  return b;
}

BallObservation held(int id, double t_s, const Eigen::Vector3d& p) {
  auto b = flying(id, t_s, p, Eigen::Vector3d::Zero());
  b.in_flight = false;
  b.held = true;
  return b;
}

Matrix6d perception_spread() { return spread(Eigen::Vector4d(0.01, 0.1, 0.01, 0.1)); }

}  // namespace

TEST(BallBook, AStateFromTheFutureIsRejectedAndCountedOnceTheClockIsKnown) {
  BallBook book{BallBookConfig{}};
  const auto far_ahead = flying(3, 2.0, {0.5, 0, 1}, {0, 0, 1});
  // before the first arm status there is no clock to judge by: taken
  EXPECT_EQ(book.take({far_ahead}, 0.0, false, kHandAtOrigin), "");
  EXPECT_TRUE(book.has(3));
  // with the clock at 1 s, a state 1 s ahead is refused with the ball and the reason
  const auto why = book.take({flying(4, 2.0, {0.5, 0, 1}, {0, 0, 1})}, 1.0, true, kHandAtOrigin);
  EXPECT_NE(why.find("ball 4 rejected"), std::string::npos) << why;
  EXPECT_FALSE(book.has(4));
  EXPECT_EQ(book.rejected(), 1);
  // too fast
  EXPECT_NE(book.take({flying(5, 1.0, {0.5, 0, 1}, {0, 0, 40})}, 1.0, true, kHandAtOrigin), "");
  EXPECT_EQ(book.rejected(), 2);
}

TEST(BallBook, TheNextBallIsTheOneThatComesDownToTheHandSoonest) {
  BallBook book{BallBookConfig{}};
  const double now = 1.0;
  // ball 1 falls from 1.0 m, ball 2 from 0.5 m: ball 2 reaches z = 0 first; ball 3 is already below the hand
  book.take({flying(1, now, {0, 0, 1.0}, {0, 0, 0}), flying(2, now, {0.1, 0, 0.5}, {0, 0, 0}),
             flying(3, now, {0, 0, -0.5}, {0, 0, -1})},
            now, true, kHandAtOrigin);
  int id = -1;
  double tc = 0;
  ASSERT_TRUE(book.next_ball(0.0, now, &id, &tc));
  EXPECT_EQ(id, 2);
  EXPECT_NEAR(tc, now + std::sqrt(2 * 0.5 / juggler::kGravity), 1e-9);
  // 20 ms before ball 2 arrives it is too late to plan its catch: ball 1 is next
  ASSERT_TRUE(book.next_ball(0.0, tc - 0.01, &id, &tc));
  EXPECT_EQ(id, 1);
  book.forget_balls();
  EXPECT_FALSE(book.next_ball(0.0, now, &id, &tc));
}

TEST(BallBook, TheBallInTheHandIsInFlightAtTheGraspPointOrReportedHeldRecently) {
  BallBook book{BallBookConfig{}};
  book.take({held(7, 1.0, {0.01, 0, 0})}, 1.0, true, kHandAtOrigin);
  EXPECT_EQ(book.ball_in_hand(Eigen::Vector3d::Zero(), 1.1, 0.04, 0.2), 7);
  EXPECT_EQ(book.ball_in_hand(Eigen::Vector3d::Zero(), 1.3, 0.04, 0.2), -1) << "reported held too long ago";
  EXPECT_EQ(book.ball_in_hand(Eigen::Vector3d(0.2, 0, 0), 1.1, 0.04, 0.2), -1) << "held elsewhere";
  book.take({flying(8, 2.0, {0, 0.02, 0}, {0, 0, 0})}, 2.0, true, kHandAtOrigin);
  EXPECT_EQ(book.ball_in_hand(Eigen::Vector3d::Zero(), 2.0, 0.04, 0.2), 8);
}

TEST(BallBook, AMeasuredFlightIsCombinedWithTheThrownOneUnderPerception) {
  BallBookConfig cfg;
  cfg.perception = true;
  BallBook book{cfg};
  // thrown at t = 1 s onto a flight that reaches (0, 0, 0) at t = 1.5 s moving down at 2 m/s
  const BallFlight thrown{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -2), 1.5};
  book.add_throw_prior(9, 1.0, thrown, 1.5);
  ASSERT_NE(book.prior_for(9, 1.2), nullptr);
  EXPECT_EQ(book.prior_for(9, 1.6), nullptr) << "after the catch";
  EXPECT_EQ(book.prior_for(10, 1.2), nullptr) << "another ball";
  // a noisy state 10 mm off the thrown flight at t = 1.2 s
  const Eigen::Vector3d on = thrown.position(1.2), v = thrown.velocity(1.2);
  book.take({flying(9, 1.2, on + Eigen::Vector3d(0.01, 0, 0), v, perception_spread())}, 1.2, true,
            kHandAtOrigin);
  ASSERT_TRUE(book.has(9));
  EXPECT_GE(book.fused_d2(9), 0);
  const double off = (book.flight(9).position(1.2) - on).x();
  EXPECT_GT(off, 0.0);
  EXPECT_LT(off, 0.01) << "the combined state lies between the measurement and the thrown flight";
  ASSERT_NE(book.measured(9), nullptr);
  EXPECT_NEAR((book.measured(9)->p0 - on).x(), 0.01, 1e-12) << "the measurement itself is kept too";
  // ground truth (no covariance) is never combined
  book.take({flying(9, 1.25, thrown.position(1.25), v)}, 1.25, true, kHandAtOrigin);
  EXPECT_EQ(book.fused_d2(9), -1);
}

TEST(BallBook, AStateIsSettledWhenItsCatchPointIsKnownWellEnoughOrTheCatchIsNear) {
  BallBookConfig cfg;
  cfg.settle_sigma_m = 0.003;
  BallBook book{cfg};
  book.take({flying(1, 1.0, {0, 0, 1}, {0, 0, 0}, perception_spread()), flying(2, 1.0, {0, 0, 1}, {0, 0, 0})},
            1.0, true, kHandAtOrigin);
  EXPECT_FALSE(book.settled(1, 1.45, 1.0, 0.2)) << "10 mm, 0.1 m/s spread 0.45 s ahead";
  EXPECT_TRUE(book.settled(1, 1.45, 1.3, 0.2)) << "the catch within the lead: plan with what there is";
  EXPECT_GT(book.catch_sigma(1, 1.45), 0.01);
  EXPECT_TRUE(book.settled(2, 1.45, 1.0, 0.2)) << "ground truth";
  EXPECT_EQ(book.catch_sigma(2, 1.45), 0.0);
}

TEST(BallBook, ABallFallenPastTheHandIsReportedOnceNotAgainAsItBounces) {
  BallBook book{BallBookConfig{}};
  const double line = 0.35, band_floor = 0.1;
  book.take({flying(0, 1.0, {0.8, 0, 0.6}, {0, 0, -2})}, 1.0, true, kHandAtOrigin);
  EXPECT_TRUE(book.take_fallen(line, band_floor).empty()) << "still above the line";
  book.take({flying(0, 1.1, {0.8, 0, 0.3}, {0, 0, -3})}, 1.1, true, kHandAtOrigin);
  EXPECT_EQ(book.take_fallen(line, band_floor), std::vector<int>{0});
  EXPECT_FALSE(book.has(0)) << "it leaves the book";
  // it bounces on the floor and comes down through the band again: the same drop, not reported again
  book.take({flying(0, 1.6, {0.8, 0, 0.15}, {0, 0, -0.5})}, 1.6, true, kHandAtOrigin);
  EXPECT_TRUE(book.take_fallen(line, band_floor).empty());
  // thrown again (seen above the line), then missed again: a new drop
  book.take({flying(0, 3.0, {0.8, 0, 0.7}, {0, 0, 1})}, 3.0, true, kHandAtOrigin);
  book.take({flying(0, 3.5, {0.8, 0, 0.2}, {0, 0, -3})}, 3.5, true, kHandAtOrigin);
  EXPECT_EQ(book.take_fallen(line, band_floor), std::vector<int>{0});
  // lying on the floor, below the band: never a drop
  book.take({flying(5, 4.0, {0.5, 0.5, -0.38}, {0, 0, -0.01})}, 4.0, true, kHandAtOrigin);
  EXPECT_TRUE(book.take_fallen(line, band_floor).empty());
}
