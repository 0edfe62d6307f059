#include "daemon/planner/translate.hpp"

#include <cmath>

namespace juggler::planner {

std::string from_lcm(const iiwa_status_t& m, ArmState* out) {
  if (m.num_joints != kNumJoints || static_cast<int>(m.joint_position_measured.size()) != kNumJoints ||
      static_cast<int>(m.joint_velocity_estimated.size()) != kNumJoints)
    return "IIWA_STATUS with " + std::to_string(m.num_joints) + " joints (expected 7)";
  for (int j = 0; j < kNumJoints; ++j) {
    out->q(j) = m.joint_position_measured[j];
    out->qd(j) = m.joint_velocity_estimated[j];
  }
  if (!out->q.allFinite() || !out->qd.allFinite()) return "IIWA_STATUS not finite";
  out->utime = m.utime;
  return "";
}

std::vector<BallObservation> from_lcm(const ball_state_t& m) {
  std::vector<BallObservation> out;
  for (int i = 0; i < m.num_balls && i < static_cast<int>(m.id.size()); ++i) {
    if (i >= static_cast<int>(m.position.size()) || i >= static_cast<int>(m.velocity.size()) ||
        m.position[i].size() < 3 || m.velocity[i].size() < 3)
      break;
    BallObservation b;
    b.id = m.id[i];
    b.utime = m.utime;
    b.p = Eigen::Vector3d(m.position[i][0], m.position[i][1], m.position[i][2]);
    b.v = Eigen::Vector3d(m.velocity[i][0], m.velocity[i][1], m.velocity[i][2]);
    b.held = i < static_cast<int>(m.held.size()) && m.held[i];
    b.in_flight = !b.held;
    out.push_back(b);
  }
  for (std::size_t i = 0; i < out.size() && i < m.covariance.size(); ++i) {
    if (m.covariance[i].size() < 36) continue;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) out[i].P(r, c) = m.covariance[i][6 * r + c];
    // a covariance that is not finite says nothing: take it as unknown (never settled), not as exact
    if (!out[i].P.allFinite()) out[i].P.setConstant(NAN);
  }
  return out;
}

plan_t to_lcm(const Plan& plan, int64_t plan_id, int64_t* next_segment_id, int64_t now_utime,
              double held_mass_kg) {
  plan_t m;
  m.utime = now_utime;
  m.plan_id = plan_id;
  for (const auto& p : plan.pieces) {
    spline_segment_t s;
    s.segment_id = (*next_segment_id)++;
    s.start_utime = to_utime(p.t0_s);
    s.degree = p.spline.degree();
    s.knots = p.spline.knots();
    s.num_knots = static_cast<int32_t>(s.knots.size());
    const auto& P = p.spline.control_points();
    s.num_control_points = static_cast<int32_t>(P.rows());
    s.control_points.assign(P.rows(), std::vector<double>(kNumJoints, 0.0));
    for (int r = 0; r < P.rows(); ++r)
      for (int j = 0; j < kNumJoints; ++j) s.control_points[r][j] = P(r, j);
    m.segments.push_back(s);
  }
  m.num_segments = static_cast<int32_t>(m.segments.size());
  for (const auto& e : plan.events) {
    gripper_event_t g;
    g.utime = to_utime(e.t_s);
    g.target_width_mm = e.width_mm;
    g.force_n = e.force_n;
    g.ball_id = e.ball_id;
    g.kind = e.close ? gripper_event_t::KIND_CLOSE : gripper_event_t::KIND_OPEN;
    m.events.push_back(g);
  }
  m.num_events = static_cast<int32_t>(m.events.size());
  m.held_mass_kg = held_mass_kg;
  return m;
}

ball_feed_request_t to_lcm(const FeedRequest& f, int64_t request_id, int64_t utime) {
  ball_feed_request_t m{};
  m.utime = utime;
  m.request_id = request_id;
  for (int k = 0; k < 3; ++k) {
    m.position[k] = f.from(k);
    m.velocity[k] = f.v(k);
  }
  m.what = f.what;
  return m;
}

}  // namespace juggler::planner
