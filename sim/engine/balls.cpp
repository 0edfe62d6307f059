// Engine: balls (launcher, perturbation), contact classification and ball / arm events.
#include <algorithm>
#include <cmath>

#include "sim/engine/engine.hpp"

namespace juggler::sim {
namespace {

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

const char* phase_name(BallPhase p) {
  switch (p) {
    case BallPhase::kIdle:
      return "idle";
    case BallPhase::kFlight:
      return "flight";
    case BallPhase::kHeld:
      return "held";
    case BallPhase::kDropped:
      return "dropped";
  }
  return "?";
}

}  // namespace

int Engine::free_ball() const {
  for (const auto& b : balls_)
    if (b.phase == BallPhase::kIdle) return b.id;
  for (const auto& b : balls_)
    if (b.phase == BallPhase::kDropped) return b.id;
  return -1;
}

void Engine::place_ball(int id, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel) {
  mjtNum* p = d_->qpos + ix_.ball_qpos[id];
  mjtNum* v = d_->qvel + ix_.ball_dof[id];
  for (int k = 0; k < 3; ++k) {
    p[k] = pos(k);
    v[k] = vel(k);
    v[3 + k] = 0;
  }
  p[3] = 1;
  p[4] = p[5] = p[6] = 0;
  balls_[id].pos = pos;
  balls_[id].vel = vel;
  balls_[id].phase = BallPhase::kFlight;
  track_[id] = BallTrack();
}

std::string Engine::check_control(const ControlRequest& req) const {
  const int n = cfg_.model.balls.count;
  switch (req.type) {
    case ControlType::kReset:
      return req.seed < 0 ? "negative seed" : "";
    case ControlType::kPause:
    case ControlType::kResume:
      return "";
    case ControlType::kLaunch:
    case ControlType::kLaunchToGripper:
      if (!finite3(req.pos) || !finite3(req.vel)) return "non-finite position or velocity";
      if (req.ball_id >= n || req.ball_id < -1)
        return "ball_id " + std::to_string(req.ball_id) + " out of range";
      if (req.type == ControlType::kLaunch && (req.pos.z() < 0 || req.pos.norm() > 10))
        return "launch position outside the cell";
      if (req.type == ControlType::kLaunch && req.vel.norm() > 30) return "launch speed above 30 m/s";
      return "";
    case ControlType::kPerturb:
      if (!finite3(req.vel) || req.vel.norm() > 30) return "bad velocity change";
      if (req.ball_id >= n || req.ball_id < -1)
        return "ball_id " + std::to_string(req.ball_id) + " out of range";
      return "";
  }
  return "unknown control type " + std::to_string(static_cast<int>(req.type));
}

std::string Engine::control(const ControlRequest& req) {
  const int n = cfg_.model.balls.count;
  if (std::string why = check_control(req); !why.empty()) return why;
  switch (req.type) {
    case ControlType::kReset:
      if (req.seed < 0) return "negative seed";
      if (req.seed != 0) cfg_.seed = static_cast<uint64_t>(req.seed);
      reset_state();
      emit(EventType::kReset, -1, -1, grasp_point(), Eigen::Vector3d::Zero(),
           "seed " + std::to_string(cfg_.seed));
      return "";
    case ControlType::kPause:
    case ControlType::kResume:
      return "";  // the clock (runner) pauses; the engine has no notion of wall time
    case ControlType::kLaunch:
    case ControlType::kLaunchToGripper: {
      if (!finite3(req.pos) || !finite3(req.vel)) return "non-finite position or velocity";
      if (req.ball_id >= n || req.ball_id < -1)
        return "ball_id " + std::to_string(req.ball_id) + " out of range";
      const int id = req.ball_id >= 0 ? req.ball_id : free_ball();
      if (id < 0) return "no free ball (all in flight or held)";
      Eigen::Vector3d from = req.pos, vel = req.vel;
      if (req.type == ControlType::kLaunchToGripper) {
        if (from.isZero()) from = cfg_.launcher.position;
        const double T = cfg_.launcher.flight_time_s;
        vel = (grasp_point() - from) / T + Eigen::Vector3d(0, 0, 0.5 * 9.81 * T);
        std::normal_distribution<double> noise(0.0, 1.0);
        for (int k = 0; k < 3; ++k) vel(k) += cfg_.launcher.noise_mps * noise(rng_);
      }
      if (from.z() < 0 || from.norm() > 10) return "launch position outside the cell";
      if (vel.norm() > 30) return "launch speed above 30 m/s";
      place_ball(id, from, vel);
      emit(EventType::kLaunch, id, -1, from, vel,
           req.type == ControlType::kLaunchToGripper ? "thrown to the grasp point" : "launched");
      return "";
    }
    case ControlType::kPerturb: {
      if (!finite3(req.vel) || req.vel.norm() > 30) return "bad velocity change";
      if (req.ball_id >= n || req.ball_id < -1)
        return "ball_id " + std::to_string(req.ball_id) + " out of range";
      for (int i = 0; i < n; ++i) {
        if (req.ball_id >= 0 && i != req.ball_id) continue;
        if (req.ball_id < 0 && balls_[i].phase == BallPhase::kIdle) continue;
        mjtNum* v = d_->qvel + ix_.ball_dof[i];
        for (int k = 0; k < 3; ++k) v[k] += req.vel(k);
      }
      return "";
    }
  }
  return "unknown control type " + std::to_string(static_cast<int>(req.type));
}

void Engine::scan_contacts() {
  const int nb = cfg_.model.balls.count;
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    int a = geom_ball_[con.geom1], b = geom_ball_[con.geom2];
    int other = con.geom2;
    if (a < 0) {
      std::swap(a, b);
      other = con.geom1;
    }
    if (a < 0) continue;  // no ball involved (cannot happen with the contact filter)
    if (b >= 0) {
      ball_contact_now_[std::min(a, b) * nb + std::max(a, b)] = 1;
      continue;
    }
    auto& t = track_[a];
    if (other == ix_.finger_geom[0])
      t.touch_left = true;
    else if (other == ix_.finger_geom[1])
      t.touch_right = true;
    else if (other == ix_.floor_geom)
      t.touch_floor = true;
    else if (std::find(ix_.arm_geoms.begin(), ix_.arm_geoms.end(), other) != ix_.arm_geoms.end())
      t.touch_arm = true;
    if (t.touch_floor && (balls_[a].phase == BallPhase::kFlight || balls_[a].phase == BallPhase::kHeld)) {
      const std::string was = phase_name(balls_[a].phase);
      balls_[a].phase = BallPhase::kDropped;
      emit(EventType::kDrop, a, -1, ball_pos(a), ball_vel(a), "touched the floor (was " + was + ")");
    }
  }
}

void Engine::update_balls() {
  const int nb = cfg_.model.balls.count;
  const double period_ms = cfg_.clock.period_us * 1e-3;
  const Eigen::Vector3d gp = grasp_point();
  for (int i = 0; i < nb; ++i) {
    auto& b = balls_[i];
    auto& t = track_[i];
    b.pos = ball_pos(i);
    b.vel = ball_vel(i);
    if (b.phase == BallPhase::kIdle) continue;
    for (int j = i + 1; j < nb; ++j) {
      const int k = i * nb + j;
      if (ball_contact_now_[k] && !ball_contact_prev_[k] && balls_[j].phase != BallPhase::kIdle)
        emit(EventType::kBallContact, i, j, 0.5 * (b.pos + ball_pos(j)), b.vel, "ball-ball contact");
    }
    if (t.touch_arm && !t.prev_touch_arm)
      emit(EventType::kArmCollision, i, -1, b.pos, b.vel, "ball hit the arm");
    t.prev_touch_arm = t.touch_arm;
    // Contacts with a squeezing finger flicker period to period (the WSG's force loop): a finger touched
    // within events.contact_hold_ms still holds the ball.
    t.since_left = t.touch_left ? 0 : t.since_left + 1;
    t.since_right = t.touch_right ? 0 : t.since_right + 1;
    const double hold_ms = cfg_.events.contact_hold_ms;
    const bool both = t.since_left * period_ms <= hold_ms && t.since_right * period_ms <= hold_ms;
    if (b.phase == BallPhase::kFlight) {
      // resting: between both fingers for catch_ms, moving against the grasp point at most catch_speed_mps on
      // average over that time (a squeezed ball vibrates in the soft contacts at up to 0.3 m/s, a few um: its
      // instantaneous speed would miss a third of the catches; a ball sliding through the fingers still
      // fails)
      const Eigen::Vector3d rel = b.pos - gp;
      if (!both) {
        t.rest_periods = 0;
      } else if (t.rest_periods++ == 0) {
        t.rest_from = rel;
      }
      const double window_s = 1e-3 * t.rest_periods * period_ms;
      if (t.rest_periods > 0 && window_s >= 1e-3 * cfg_.events.catch_ms &&
          (rel - t.rest_from).norm() > cfg_.events.catch_speed_mps * window_s) {
        t.rest_periods = 1;  // moved too much: a new window from here
        t.rest_from = rel;
      }
      if (t.rest_periods * period_ms >= cfg_.events.catch_ms && t.rest_periods > 1) {
        b.phase = BallPhase::kHeld;
        t.off_periods = 0;
        emit(EventType::kCatch, i, -1, b.pos, b.vel,
             "resting between both fingers, " + std::to_string(static_cast<int>(1e3 * (b.pos - gp).norm())) +
                 " mm from the grasp point");
      }
    } else if (b.phase == BallPhase::kHeld) {
      t.off_periods = both ? 0 : t.off_periods + 1;
      if (t.off_periods * period_ms >= cfg_.events.release_ms) {
        b.phase = BallPhase::kFlight;
        t.rest_periods = 0;
        std::string detail = "left the fingers";
        if (cfg_.faults.release_velocity_sigma > 0) {  // fault knob: perturb the release velocity
          const Eigen::Vector3d dv =
              release_perturbation(b.vel, cfg_.faults.release_velocity_sigma, fault_rng_);
          mjtNum* v = d_->qvel + ix_.ball_dof[i];
          for (int k = 0; k < 3; ++k) v[k] += dv(k);
          b.vel += dv;
          ++releases_perturbed_;
          detail += "; velocity perturbed by " +
                    std::to_string(static_cast<int>(std::lround(1e3 * dv.norm()))) + " mm/s";
        }
        emit(EventType::kRelease, i, -1, b.pos, b.vel, detail);
      }
    }
  }
  ball_contact_prev_.swap(ball_contact_now_);
}

void Engine::check_arm_floor() {
  // The arm does not collide with the floor (mount_height_m below the base) in the physics (contact filter);
  // report it as an event.
  bool below = false;
  std::string which;
  for (int g : ix_.arm_geoms) {
    const mjtNum* p = d_->geom_xpos + 3 * g;
    const mjtNum* R = d_->geom_xmat + 9 * g;
    const double r = m_->geom_size[3 * g], half = m_->geom_size[3 * g + 1];
    const double zmin = std::min(p[2] + half * R[8], p[2] - half * R[8]) - r;
    if (zmin < -cfg_.robot.mount_height_m) {
      below = true;
      which = mj_id2name(m_.get(), mjOBJ_GEOM, g);
      break;
    }
  }
  if (below && !arm_floor_prev_)
    emit(EventType::kArmCollision, -1, -1, grasp_point(), Eigen::Vector3d::Zero(),
         which + " touches the floor");
  arm_floor_prev_ = below;
}

}  // namespace juggler::sim
