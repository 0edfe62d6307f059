// Designing the pattern a run juggles, once, at start: the configured pattern, or (when its dwell does not
// fit its apex) the feasible dwell whose re-plans absorb the most catch offsets, aimed at the middle of what
// the re-plans absorb. The result is the planner's nominal (Planner::nominal()); re-planning only reads it,
// and only learning the release's error (Planner::learn_release) recomputes it.
#pragma once

#include <string>

#include "daemon/planner/planner.hpp"

namespace juggler::planner {

struct PatternDesign {
  PatternSpec spec;  //!< the pattern in force (its dwell may be the chosen one)
  std::string why;   //!< "" when feasible, else the reason
};

//! Sets `planner`'s pattern from cfg.pattern; splice_after_s: how soon after a throw a re-plan starts.
PatternDesign design_pattern(Planner& planner, const PlannerConfig& cfg, double splice_after_s);

}  // namespace juggler::planner
