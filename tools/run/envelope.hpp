// The feasibility envelope a run's summary quotes (each pattern runs under the manufacturer profile
// where the envelope has it, else under the seed profile, with the envelope's figures quoted in the summary).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace juggler::run {

//! The envelope of `balls` on `robot` under both limit profiles (the planner's default configuration and
//! contact model, daemon/planner/feasibility.hpp), and whether the run's apex `height_m` lies in it under
//! `profile`: {balls, height_m, contact, runs_under, manufacturer: {exists, apex_max_m, beat_s, dwell_s,
//! binding, blocked_by}, seed: {...}, height_feasible, why}. A few seconds of computation; throws on a bad
//! robot name or configuration.
nlohmann::json envelope_json(const std::string& robot, int balls, double height_m, const std::string& profile,
                             const std::string& gripper = "wsg50", double ball_radius_m = 0.02,
                             const std::string& contact = "");

//! One line for the human summary, from envelope_json's object.
std::string envelope_line(const nlohmann::json& envelope);

}  // namespace juggler::run
