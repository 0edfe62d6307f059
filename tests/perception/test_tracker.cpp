// Ballistic Kalman tracking, association with stable ids, the held ball, and frame-set assembly.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "daemon/perception/frame_set.hpp"
#include "daemon/perception/tracker.hpp"

using namespace juggler::perception;

namespace {

BallDetection det(const Eigen::Vector3d& p, double sigma = 0.001) {
  BallDetection d;
  d.center = p;
  d.covariance = sigma * sigma * Eigen::Matrix3d::Identity();
  d.num_points = 50;
  d.num_cameras = 3;
  return d;
}

//! A gripper closed on a ball at `grasp`.
GripperState holding_at(const Eigen::Vector3d& grasp) {
  GripperState grip;
  grip.valid = true;
  grip.holding = true;
  grip.grasp_point_m = grasp;
  return grip;
}

Eigen::Vector3d ballistic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, double t) {
  return p0 + v0 * t + 0.5 * Eigen::Vector3d(0, 0, -9.81) * t * t;
}

}  // namespace

TEST(Tracker, BallisticVelocityConverges) {
  BallTracker tr;
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.001);
  const Eigen::Vector3d p0(0.4, 0, 0.8), v0(0.3, -0.2, 3.0);
  for (int k = 0; k <= 30; ++k) {
    const double t = k / 60.0;
    tr.update(static_cast<std::int64_t>(t * 1e6),
              {det(ballistic(p0, v0, t) + Eigen::Vector3d(g(rng), g(rng), g(rng)))});
  }
  ASSERT_EQ(tr.num_confirmed(), 1);
  const Track& t = tr.tracks()[0];
  const double tf = 30 / 60.0;
  EXPECT_LT((t.x.head<3>() - ballistic(p0, v0, tf)).norm(), 0.002);
  EXPECT_LT((t.x.tail<3>() - (v0 + Eigen::Vector3d(0, 0, -9.81) * tf)).norm(), 0.08);
  EXPECT_GT(t.quality(30), 0.95);
  EXPECT_LT(t.P(3, 3), 0.01);
}

TEST(Tracker, CrossingBallsKeepTheirIds) {
  BallTracker tr;
  // Two balls thrown towards each other, passing 5 cm apart.
  const Eigen::Vector3d a0(0.0, 0, 1.0), av(1.0, 0, 2.0), b0(0.6, 0.05, 1.0), bv(-1.0, 0, 2.0);
  int id_a = -1, id_b = -1;
  for (int k = 0; k <= 40; ++k) {
    const double t = k / 60.0;
    std::vector<BallDetection> d{det(ballistic(a0, av, t)), det(ballistic(b0, bv, t))};
    if (k % 2) std::swap(d[0], d[1]);  // detection order carries no identity
    tr.update(static_cast<std::int64_t>(t * 1e6), d);
    if (k == 5) {
      for (const auto& tk : tr.tracks()) ((tk.x.x() < 0.3) ? id_a : id_b) = tk.id;
    }
  }
  ASSERT_EQ(tr.num_confirmed(), 2);
  ASSERT_NE(id_a, -1);
  for (const auto& tk : tr.tracks()) {
    if (tk.id == id_a)
      EXPECT_GT(tk.x.x(), 0.3);  // a moved to +x
    else if (tk.id == id_b)
      EXPECT_LT(tk.x.x(), 0.3);
    else
      ADD_FAILURE() << "unexpected new track " << tk.id;
  }
}

TEST(Tracker, HeldBallIsKnownWithoutDetectionsAndFliesOnRelease) {
  BallTracker tr;
  GripperState grip = holding_at({0.5, 0, 0.9});
  tr.update(0, {}, grip);  // hidden by the fingers: still there
  ASSERT_EQ(tr.num_confirmed(), 1);
  EXPECT_TRUE(tr.tracks()[0].held);
  const int id = tr.tracks()[0].id;
  tr.update(16667, {det(grip.grasp_point_m + Eigen::Vector3d(0.005, 0, 0))}, grip);  // seen: same ball
  ASSERT_EQ(tr.tracks().size(), 1u);
  grip.velocity_mps = Eigen::Vector3d(0, 0, 3);
  tr.update(33333, {}, grip);
  grip.holding = false;  // release
  const Eigen::Vector3d p0 = grip.grasp_point_m, v0 = grip.velocity_mps;
  for (int k = 1; k <= 10; ++k) {
    const double t = k / 60.0;
    tr.update(33333 + static_cast<std::int64_t>(t * 1e6), {det(ballistic(p0, v0, t))}, grip);
  }
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_EQ(tr.tracks()[0].id, id);
  EXPECT_FALSE(tr.tracks()[0].held);
  EXPECT_NEAR(tr.tracks()[0].x[5], 3 - 9.81 * 10 / 60.0, 0.05);
}

// The grip is seen to open while the hand still throws: the ball leaves the pads 0.25 m/s faster than the
// hand moved at the last held frame (measured in the loop: 0.24 m/s), and 4 mm from where the track held it
// (the held offset comes from detections the fingers half hide). The flight's first detections, not the
// hand, must set the track's velocity (the planner predicts the catch from it 0.2-0.3 s ahead).
TEST(Tracker, ReleasedBallTakesItsVelocityFromTheFlight) {
  auto velocity_error_after = [](double release_pos_sigma, double release_vel_sigma, int frames) {
    TrackerParams prm;
    prm.release_position_sigma_m = release_pos_sigma;
    prm.release_velocity_sigma_mps = release_vel_sigma;
    BallTracker tr(prm);
    const Eigen::Vector3d g0(0.8, 0.05, 0.6), vh(0, 0, 1.5);
    GripperState grip = holding_at(g0);
    grip.velocity_mps = vh;
    for (int k = 0; k <= 10; ++k) {  // carried up at 1.5 m/s, hidden by the fingers
      grip.grasp_point_m = g0 + vh * (k * 16667e-6);
      tr.update(k * 16667, {}, grip);
    }
    grip.holding = false;
    const std::int64_t t0 = 10 * 16667;
    const Eigen::Vector3d p0 = grip.grasp_point_m + Eigen::Vector3d(0.004, 0, 0), v0(0.02, 0.03, 1.75);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0, 0.001);
    for (int k = 1; k <= frames; ++k) {
      const double t = k / 60.0;
      tr.update(t0 + static_cast<std::int64_t>(t * 1e6),
                {det(ballistic(p0, v0, t) + Eigen::Vector3d(g(rng), g(rng), g(rng)))}, grip);
    }
    EXPECT_EQ(tr.tracks().size(), 1u);
    EXPECT_FALSE(tr.tracks()[0].held);
    const Eigen::Vector3d v = v0 + Eigen::Vector3d(0, 0, -9.81) * (frames / 60.0);
    return (tr.tracks()[0].x.tail<3>() - v).norm();
  };
  const TrackerParams d;
  // 4 frames (67 ms; the planner re-plans 61 ms after the throw): with the release spreads the velocity is
  // within the noise of the 1 mm detections; trusting the held state (1 mm, 0.1 m/s) or its position alone
  // (1 mm, 0.5 m/s) leaves 2.5x that (seeded noise: deterministic)
  EXPECT_LT(velocity_error_after(d.release_position_sigma_m, d.release_velocity_sigma_mps, 4), 0.035);
  EXPECT_GT(velocity_error_after(0.001, 0.1, 4), 0.045);
  EXPECT_GT(velocity_error_after(0.001, d.release_velocity_sigma_mps, 4), 0.045);
  // and it keeps converging (10 frames)
  EXPECT_LT(velocity_error_after(d.release_position_sigma_m, d.release_velocity_sigma_mps, 10), 0.025);
}

TEST(Tracker, HeldBallSitsWhereItIsSeenInTheHandAndTurnsWithIt) {
  BallTracker tr;
  GripperState grip = holding_at({0.5, 0, 0.9});
  const Eigen::Vector3d in_hand(0.0, 0.006, 0.004);  // the ball sits 7 mm off the grasp point
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 0.001);
  for (int k = 0; k < 20; ++k)
    tr.update(k * 16667, {det(grip.grasp_point_m + in_hand + Eigen::Vector3d(g(rng), g(rng), g(rng)))}, grip);
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_LT((tr.tracks()[0].x.head<3>() - (grip.grasp_point_m + in_hand)).norm(), 0.001);
  // The hand turns 90 degrees about z and moves: the ball goes with it, hidden.
  grip.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  grip.grasp_point_m += Eigen::Vector3d(0.1, 0, 0);
  grip.angular_velocity_rps = Eigen::Vector3d(0, 0, 2);
  tr.update(20 * 16667, {}, grip);
  const Track& t = tr.tracks()[0];
  const Eigen::Vector3d r = grip.rotation * in_hand;
  EXPECT_LT((t.x.head<3>() - (grip.grasp_point_m + r)).norm(), 0.001);
  EXPECT_LT((t.x.tail<3>() - grip.angular_velocity_rps.cross(r)).norm(), 0.002);
  EXPECT_TRUE(t.held);
}

TEST(Tracker, BallThatBouncesOffAFingerKeepsItsId) {
  BallTracker tr;
  const Eigen::Vector3d p0(0.4, 0, 1.0), v0(0.0, 0.5, 2.0);
  for (int k = 0; k <= 20; ++k) {
    const double t = k / 60.0;
    tr.update(static_cast<std::int64_t>(t * 1e6), {det(ballistic(p0, v0, t))});
  }
  ASSERT_EQ(tr.num_confirmed(), 1);
  const int id = tr.tracks()[0].id;
  // Bounce: the y velocity reverses (far outside the filter's gate), then free flight again.
  const double tb = 20 / 60.0;
  const Eigen::Vector3d pb = ballistic(p0, v0, tb), vb(0.0, -0.8, 2.0 - 9.81 * tb);
  for (int k = 1; k <= 15; ++k) {
    const double t = k / 60.0;
    tr.update(static_cast<std::int64_t>((tb + t) * 1e6), {det(ballistic(pb, vb, t))});
    ASSERT_EQ(tr.tracks().size(), 1u) << "a second track after the bounce, frame " << k;
    EXPECT_EQ(tr.tracks()[0].id, id);
  }
  const Track& t = tr.tracks()[0];
  EXPECT_EQ(t.reacquired, 1);
  EXPECT_LT((t.x.head<3>() - ballistic(pb, vb, 15 / 60.0)).norm(), 0.002);
  EXPECT_LT((t.x.tail<3>() - (vb + Eigen::Vector3d(0, 0, -9.81 * 15 / 60.0))).norm(), 0.05);
}

TEST(Tracker, LostTrackIsDropped) {
  BallTracker tr;
  for (int k = 0; k < 5; ++k) tr.update(k * 16667, {det({0, 0, 1})});
  ASSERT_EQ(tr.num_confirmed(), 1);
  tr.update(5 * 16667 + 400000, {});
  EXPECT_EQ(tr.tracks().size(), 0u);
}

TEST(FrameSet, CompletesWithAllCamerasAndCarriesOnWhenOneStops) {
  FrameSetAssembler a(3, 100000);
  auto frame = [](int cam, std::int64_t t) {
    DecodedFrame f;
    f.camera = cam;
    f.utime = t;
    return f;
  };
  // Start-up: cameras come alive one by one.
  int sets = 0;
  for (std::int64_t t = 0; t < 10 * 16667; t += 16667)
    for (int c = 0; c < 3; ++c) sets += a.add(frame(c, t)).has_value() ? 1 : 0;
  EXPECT_GE(sets, 9);
  // Steady state: one set per instant, with three frames.
  auto s = std::optional<FrameSet>();
  for (int c = 0; c < 3; ++c) s = a.add(frame(c, 200000));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->frames.size(), 3u);
  EXPECT_EQ(s->utime, 200000);
  // Camera 2 stops: the set at 216667 is flushed by the next instant, then sets complete without it.
  a.add(frame(0, 216667));
  a.add(frame(1, 216667));
  std::int64_t t = 233334;
  std::optional<FrameSet> last;
  for (int k = 0; k < 10; ++k, t += 16667) {
    auto r = a.add(frame(0, t));
    if (r) last = r;
    r = a.add(frame(1, t));
    if (r) last = r;
  }
  ASSERT_TRUE(last);
  EXPECT_EQ(last->frames.size(), 2u);
  EXPECT_EQ(last->utime, t - 16667);  // complete at once: camera 2 is no longer waited for
  EXPECT_FALSE(a.camera_ok(2, t));
  EXPECT_TRUE(a.camera_ok(0, t - 16667));
  // Late frames are counted, not used.
  const auto late_before = a.health()[2].late;
  EXPECT_FALSE(a.add(frame(2, 216667)).has_value());
  EXPECT_EQ(a.health()[2].late, late_before + 1);
}

// The simulator's schedule (sim/cameras/camera_publisher.cpp): after each period a frame goes out when the
// period's end has reached the next slot round(k * 1e6 / rate). Perception must find a set due at exactly
// the statuses that follow one, at every FRI period and a few camera rates, and at none without a status
// before it.
TEST(FrameSet, ASetIsDueAtExactlyTheStatusesThatFollowOne) {
  for (const double rate : {60.0, 30.0, 90.0, 25.0})
    for (const std::int64_t period : {1000, 2000, 5000}) {
      const double slot_us = 1e6 / rate;
      std::int64_t next_slot = 0, count = 0;
      int frames = 0, due = 0;
      for (std::int64_t t = period; t <= 3000000; t += period) {
        bool rendered = false;
        if (t >= next_slot) {
          while (next_slot <= t) next_slot = std::llround(static_cast<double>(++count) * slot_us);
          rendered = true;
          ++frames;
        }
        const bool d = frame_set_due(t - period, t, rate);
        EXPECT_EQ(d, rendered) << rate << " Hz, " << period << " us, status at " << t;
        due += d;
      }
      EXPECT_EQ(due, frames);
      EXPECT_NEAR(frames, 3 * rate, 1) << rate << " Hz, " << period << " us";
      EXPECT_FALSE(frame_set_due(-1, period, rate)) << "no status before: nothing known to wait for";
    }
  // A lost status in between: the set rendered at it is still due at the next.
  EXPECT_TRUE(frame_set_due(16000, 18000, 60.0));  // slot 16667, rendered at 17000
  EXPECT_FALSE(frame_set_due(17000, 18000, 60.0));
}
