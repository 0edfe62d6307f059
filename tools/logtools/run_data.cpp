// load_run: one pass over the log with the generated message classes, types checked by fingerprint.
#include "tools/logtools/run_data.hpp"

#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/sim_event_t.hpp>

#include "msgs/lcm_check.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/log_summary.hpp"

namespace juggler::tools {

namespace {
// A damaged or forged event may claim counts the bytes do not hold (the generated decoders size arrays from
// them first): its lengths are walked against the schema before it is decoded, and it must decode whole.
template <class M>
bool decode_whole(const lcm::LogEvent* ev, M& m) {
  const auto* lengths = lcmtypes::project_length_checker();
  if (!lengths || !lengths->check(ev->data, static_cast<size_t>(ev->datalen)).empty()) return false;
  try {
    return m.decode(ev->data, 0, ev->datalen) == ev->datalen;
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace

RunData load_run(const std::string& log_path, const lcmtypes::TypeRegistry& reg) {
  RunData run;
  lcmtypes::LogReader reader(log_path);
  bool have_t0 = false;
  int64_t first_ts = -1;
  struct Pending {
    int64_t utime;
    RunEvent ev;
  };
  std::vector<std::pair<int64_t, std::pair<int, double>>>
      ball_samples;  // (utime, (id, z)) before t0 is known
  std::vector<Pending> pending;
  while (const lcm::LogEvent* ev = reader.next()) {
    ++run.messages;
    if (ev->datalen < 8) continue;
    if (first_ts < 0) first_ts = ev->timestamp;
    const int64_t fp = lcmtypes::read_fingerprint(ev->data, static_cast<size_t>(ev->datalen));
    if (fp == iiwa_status_t::getHash() && ev->channel == "IIWA_STATUS") {
      iiwa_status_t s;
      if (!decode_whole(ev, s) || s.num_joints != 7) continue;
      if (!have_t0) {
        run.t0_utime = s.utime;
        have_t0 = true;
      }
      run.t_s.push_back(1e-6 * static_cast<double>(s.utime - run.t0_utime));
      run.arrival_s.push_back(1e-6 * static_cast<double>(ev->timestamp - first_ts));
      for (int j = 0; j < 7; ++j) {
        run.q[j].push_back(s.joint_position_measured[j]);
        run.q_cmd[j].push_back(s.joint_position_commanded[j]);
        run.qd[j].push_back(s.joint_velocity_estimated[j]);
        run.tau_meas[j].push_back(-s.joint_torque_measured[j]);
        run.tau_cmd[j].push_back(-s.joint_torque_commanded[j]);
      }
    } else if (fp == ball_truth_t::getHash() && ev->channel == "BALL_TRUTH") {
      ball_truth_t b;
      if (!decode_whole(ev, b)) continue;
      for (int i = 0; i < b.num_balls; ++i) ball_samples.push_back({b.utime, {b.id[i], b.position[i][2]}});
    } else if (fp == sim_event_t::getHash() && ev->channel == "SIM_EVENT") {
      sim_event_t e;
      if (!decode_whole(ev, e)) continue;
      pending.push_back(
          {e.utime, {0.0, constant_name(reg, "juggler.sim_event_t", "TYPE_", e.type), e.ball_id}});
    }
  }
  if (!have_t0) {
    if (!ball_samples.empty())
      run.t0_utime = ball_samples.front().first;
    else if (!pending.empty())
      run.t0_utime = pending.front().utime;
  }
  for (const auto& [u, s] : ball_samples) {
    BallSeries& b = run.balls[s.first];
    b.t_s.push_back(1e-6 * static_cast<double>(u - run.t0_utime));
    b.z_m.push_back(s.second);
  }
  for (auto& p : pending) {
    p.ev.t_s = 1e-6 * static_cast<double>(p.utime - run.t0_utime);
    run.events.push_back(p.ev);
  }
  run.damage = reader.damage_description();
  return run;
}

std::vector<double> derivative(const std::vector<double>& t, const std::vector<double>& y) {
  const size_t n = std::min(t.size(), y.size());
  std::vector<double> d(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : i;
    const double dt = t[b] - t[a];
    d[i] = dt > 0 ? (y[b] - y[a]) / dt : 0.0;
  }
  return d;
}

}  // namespace juggler::tools
