#include "daemon/planner/pattern.hpp"

#include <spdlog/spdlog.h>

namespace juggler::planner {

PatternDesign design_pattern(Planner& pl, const PlannerConfig& cfg, double splice_after_s) {
  PatternDesign d{cfg.pattern, pl.set_pattern(cfg.pattern)};
  if (!d.why
           .empty()) {  // the configured dwell does not fit this apex: take the feasible dwell with most room
    const auto ch = choose_dwell(pl, cfg.pattern, splice_after_s);
    if (ch.ok) {
      spdlog::info(
          "dwell {:.2f} s is infeasible ({}); using dwell {:.3f} s (of {} feasible, its re-plans absorb "
          "{:.0f} % of catch offsets within 20 mm)",
          cfg.pattern.dwell_s, d.why, ch.spec.dwell_s, ch.feasible, 100 * ch.coverage);
      d.spec = ch.spec;
      d.why.clear();
    }
  }
  if (d.why.empty()) {  // aim at the middle of the catch offsets the re-plans absorb
    const auto why = pl.centre_aim(cfg.aim_centre_max_m, splice_after_s);
    const Eigen::Vector2d a = pl.aim_offset();
    if (!why.empty())
      spdlog::warn("aim point kept at the catch point: {}", why);
    else if (a.norm() > 0)
      spdlog::info(
          "aim point {:.1f} {:.1f} mm from the catch point: the middle of the offsets the re-plans absorb",
          1e3 * a.x(), 1e3 * a.y());
  }
  if (!d.why.empty()) {
    spdlog::warn("pattern {} ball(s), apex {:.2f} m, dwell {:.2f} s is infeasible: {}", cfg.pattern.balls,
                 cfg.pattern.apex_m, cfg.pattern.dwell_s, d.why);
  } else {
    const auto& n = pl.nominal();
    spdlog::info(
        "pattern {} ball(s): apex {:.2f} m, beat {:.3f} s, dwell {:.3f} s, throw {:.2f} m/s, catch at "
        "[{:.3f} {:.3f} {:.3f}]",
        cfg.pattern.balls, cfg.pattern.apex_m, n.beat_s, n.spec.dwell_s, n.ballistic.v_throw.norm(),
        n.p_catch.x(), n.p_catch.y(), n.p_catch.z());
  }
  return d;
}

}  // namespace juggler::planner
