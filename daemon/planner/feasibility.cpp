#include "feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace juggler::planner {

std::string limit_label(LimitKind k, int joint) {
  std::string s = limit_name(k);
  if (joint >= 0) s += " joint " + std::to_string(joint + 1);
  return s;
}

bool feasible_apex(Planner& pl, int balls, double apex, const EnvelopeOptions& o, double* dwell_out, std::string* why) {
  double best_margin = -1;
  bool found = false;
  std::string last;
  for (double D = o.dwell_min_s; D <= o.dwell_max_s + 1e-9; D += o.dwell_step_s) {
    const auto err = pl.set_pattern({balls, apex, D});
    if (!err.empty()) {
      // prefer a reason from the optimiser over a timing reason
      if (last.empty() || pl.nominal().binding != LimitKind::Solver) last = err;
      continue;
    }
    const auto& c = pl.nominal().cycle_check;
    const double m = std::min({c.margin_velocity, c.margin_acceleration, c.margin_torque});
    if (m > best_margin) {
      best_margin = m;
      found = true;
      if (dwell_out) *dwell_out = D;
    }
  }
  if (why) *why = last;
  return found;
}

EnvelopeEntry search_pattern(Planner& pl, int balls, const EnvelopeOptions& o) {
  EnvelopeEntry e;
  e.balls = balls;
  std::set<double> grid;
  for (double h = o.apex_min_m; h <= o.apex_max_m + 1e-9; h += o.apex_step_m) grid.insert(std::round(h * 1000) / 1000);
  for (double h : o.extra_heights_m) grid.insert(h);
  std::string blocked;
  for (double h : grid) {
    double D = 0;
    std::string why;
    const bool ok = feasible_apex(pl, balls, h, o, &D, &why);
    e.patterns_tried += static_cast<int>((o.dwell_max_s - o.dwell_min_s) / o.dwell_step_s) + 1;
    e.heights.push_back({h, ok});
    if (ok) {
      e.exists = true;
      e.apex_m = h;
      e.dwell_s = D;
      blocked.clear();
    } else if (e.exists && blocked.empty()) {
      blocked = why;
    } else if (!e.exists) {
      // keep the reason from the highest apex that is not just the pattern timing
      const bool timing = why.find("too short") != std::string::npos || why.find("no time") != std::string::npos;
      if (e.blocked_by.empty() || !timing) e.blocked_by = why;
    }
  }
  if (e.exists) {
    e.blocked_by = blocked.empty() ? "none up to the grid's top" : blocked;
    pl.set_pattern({balls, e.apex_m, e.dwell_s});
    const auto& n = pl.nominal();
    e.beat_s = n.beat_s;
    e.flight_s = n.flight_s;
    e.throw_speed_mps = n.ballistic.v_throw.norm();
    e.binding = limit_label(n.cycle_check.binding, n.cycle_check.binding_joint);
  }
  return e;
}

}  // namespace juggler::planner
