// summary.json's "faults" and "memory": what each fault of a scenario injected, what the bus and the
// supervisor saw, and whether the run survived it; per-process resident memory over the run.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "tools/launch/scenario.hpp"
#include "tools/launch/supervisor.hpp"
#include "tools/run/summary.hpp"

namespace juggler::run {

//! The instants summarize_log must take counters at: for each fault when it fired (the end of the log when it
//! never did), then for each fault when it ended (a pause: its SIGCONT; a started process such as the
//! malformed flood: its exit; any other: when it fired).
std::vector<int64_t> fault_marks(const launch::Outcome& outcome,
                                 const std::vector<launch::FaultSpec>& faults);

//! "faults": {"list": [one object per fault], "survived", "restarts", "exits", "process_failure", ...}.
//! `summary.at_marks` must come from fault_marks(outcome). `*all_survived` is false when any fault was
//! not survived (see docs/tools.md "Faults" for the checks of each kind).
nlohmann::json faults_json(const launch::Scenario& scenario, const launch::Outcome& outcome,
                           const Summary& summary, bool* all_survived);

//! "memory": per process instance start / max / end RSS and growth, the growth after the warm-up and its
//! trend. `*within_limit` is false when the scenario's memory.max_growth_mb is exceeded by any process.
nlohmann::json memory_json(const launch::Scenario& scenario, const launch::Outcome& outcome, double period_s,
                           bool* within_limit);

}  // namespace juggler::run
