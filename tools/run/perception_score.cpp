#include "tools/run/perception_score.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace juggler::run {

namespace {

template <class T>
Eigen::Vector3d row(const T& v, int i) {
  return {v[i][0], v[i][1], v[i][2]};
}

double rms_mm(double sq, long n) { return n ? 1e3 * std::sqrt(sq / n) : -1; }

}  // namespace

double StateScore::rate_hz() const {
  return last_utime > first_utime ? (states - 1) / ((last_utime - first_utime) * 1e-6) : 0;
}
double StateScore::flight_rms_mm() const { return rms_mm(flight_pos_sq, flight_matched); }
double StateScore::flight_vel_rms_mps() const {
  return flight_matched ? std::sqrt(flight_vel_sq / flight_matched) : -1;
}
double StateScore::held_rms_mm() const { return rms_mm(held_pos_sq, held_matched); }

StateScorer::StateScorer(std::vector<perception::CameraModel> cameras, double match_m, double spurious_m,
                         double spurious_range_m)
    : cams_(std::move(cameras)), match_m_(match_m), spurious_m_(spurious_m), range_m_(spurious_range_m) {}

void StateScorer::add_truth(const juggler::ball_truth_t& t) {
  if (!truth_.empty() && t.utime <= truth_.back().utime) return;  // re-published (lockstep) or out of order
  truth_.push_back(t);
  while (truth_.front().utime < t.utime - 1000000) truth_.pop_front();
  while (!pending_.empty() && pending_.front().utime <= t.utime) {
    evaluate(pending_.front());
    pending_.pop_front();
  }
}

void StateScorer::add_state(const juggler::ball_state_t& s, std::int64_t recv_us) {
  if (s.source != "perception") return;
  if (recv_us > 0) state_recv_us_[s.utime] = recv_us;
  if (!truth_.empty() && truth_.back().utime >= s.utime)
    evaluate(s);
  else
    pending_.push_back(s);
}

void StateScorer::add_frame(std::int64_t utime, std::int64_t recv_us) {
  auto& r = frame_recv_us_[utime];
  r = std::max(r, recv_us);
}

const StateScore& StateScorer::finish() {
  for (const auto& s : pending_) evaluate(s);
  pending_.clear();
  score_.latency_ms.clear();
  for (const auto& [utime, recv] : state_recv_us_) {
    const auto f = frame_recv_us_.find(utime);
    if (f != frame_recv_us_.end()) score_.latency_ms.push_back(1e-3 * static_cast<double>(recv - f->second));
  }
  std::sort(score_.latency_ms.begin(), score_.latency_ms.end());
  return score_;
}

void StateScorer::evaluate(const juggler::ball_state_t& s) {
  StateScore& r = score_;
  ++r.states;
  if (r.first_utime < 0) r.first_utime = s.utime;
  r.last_utime = std::max(r.last_utime, s.utime);
  const auto at =
      std::lower_bound(truth_.begin(), truth_.end(), s.utime,
                       [](const juggler::ball_truth_t& t, std::int64_t u) { return t.utime < u; });
  if (at == truth_.end() || at->utime != s.utime) {
    ++r.states_without_truth;
    return;
  }
  const juggler::ball_truth_t& t = *at;
  for (int b = 0; b < t.num_balls; ++b) {
    const bool held = t.phase[b] == juggler::ball_truth_t::PHASE_HELD;
    if (!held && t.phase[b] != juggler::ball_truth_t::PHASE_FLIGHT) continue;
    const Eigen::Vector3d p = row(t.position, b);
    int nearest = -1;
    double d = match_m_;
    for (int i = 0; i < s.num_balls; ++i)
      if ((row(s.position, i) - p).norm() < d) d = (row(s.position, i) - p).norm(), nearest = i;
    ++(held ? r.held_frames : r.flight_frames);
    if (nearest < 0) continue;
    const auto last = last_id_.find(t.id[b]);
    if (last != last_id_.end() && last->second != s.id[nearest]) ++r.id_changes;
    last_id_[t.id[b]] = s.id[nearest];
    if (held) {
      ++r.held_matched;
      r.held_flagged += s.held[nearest] ? 1 : 0;
      r.held_pos_sq += d * d;
      r.held_pos_max = std::max(r.held_pos_max, d);
    } else {
      ++r.flight_matched;
      r.flight_pos_sq += d * d;
      r.flight_pos_max = std::max(r.flight_pos_max, d);
      r.flight_vel_sq += (row(s.velocity, nearest) - row(t.velocity, b)).squaredNorm();
    }
  }
  for (int i = 0; i < s.num_balls; ++i) {
    const Eigen::Vector3d e = row(s.position, i);
    if (!cams_.empty()) {
      double seen_from = 1e9;  // the nearest camera whose image holds the estimate
      for (const auto& cam : cams_) {
        const Eigen::Vector3d uvz = cam.project(e);
        if (uvz.z() > 0 && uvz.x() >= 0 && uvz.x() < cam.width && uvz.y() >= 0 && uvz.y() < cam.height)
          seen_from = std::min(seen_from, uvz.z());
      }
      if (seen_from > range_m_) continue;
    }
    double best = 1e9;
    for (auto it = std::make_reverse_iterator(at + 1); it != truth_.rend() && it->utime >= s.utime - 120000;
         ++it)
      for (int b = 0; b < it->num_balls; ++b) best = std::min(best, (e - row(it->position, b)).norm());
    if (best > spurious_m_) ++r.spurious;
  }
}

nlohmann::json to_json(const StateScore& s) {
  auto opt = [](double v) { return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v); };
  auto pct = [&](double q) {
    return s.latency_ms.empty()
               ? nlohmann::json(nullptr)
               : nlohmann::json(s.latency_ms[static_cast<std::size_t>(q * (s.latency_ms.size() - 1))]);
  };
  return {{"ball_states", s.states},
          {"ball_states_per_s", s.rate_hz()},
          {"states_without_truth", s.states_without_truth},
          {"flight",
           {{"ball_frames", s.flight_frames},
            {"matched", s.flight_matched},
            {"position_rms_mm", opt(s.flight_rms_mm())},
            {"position_max_mm",
             s.flight_matched ? nlohmann::json(1e3 * s.flight_pos_max) : nlohmann::json(nullptr)},
            {"velocity_rms_mps", opt(s.flight_vel_rms_mps())}}},
          {"held",
           {{"ball_frames", s.held_frames},
            {"matched", s.held_matched},
            {"flagged_held", s.held_flagged},
            {"position_rms_mm", opt(s.held_rms_mm())}}},
          {"id_changes", s.id_changes},
          {"spurious", s.spurious},
          {"latency_ms", {{"p50", pct(0.5)}, {"p99", pct(0.99)}, {"sets", s.latency_ms.size()}}}};
}

std::vector<perception::CameraModel> configured_cameras() {
  try {
    return perception::load_camera_models(
        ConfigNode::load_file(config_dir() + "/perception.yaml")["cameras"]);
  } catch (const std::exception&) {
    return {};
  }
}

bool image_array_utime(const void* data, int size, std::int64_t& utime) {
  std::int64_t hash = 0;
  if (size < 8 || __int64_t_decode_array(data, 0, size, &hash, 1) != 8 ||
      hash != juggler::image_array_t::getHash())
    return false;
  juggler::header_t h;
  if (h._decodeNoHash(data, 8, size - 8) < 0) return false;
  utime = h.utime;
  return true;
}

}  // namespace juggler::run
