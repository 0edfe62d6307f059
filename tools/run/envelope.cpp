#include "tools/run/envelope.hpp"

#include <cstdio>
#include <vector>

#include "daemon/planner/feasibility.hpp"
#include "daemon/planner/planner_config.hpp"

namespace juggler::run {

nlohmann::json envelope_json(const std::string& robot, int balls, double height_m, const std::string& profile,
                             const std::string& gripper, double ball_radius_m, const std::string& contact) {
  using namespace juggler::planner;
  nlohmann::json out{{"balls", balls},
                     {"height_m", height_m},
                     {"runs_under", profile},
                     {"gripper", gripper},
                     {"ball_radius_m", ball_radius_m}};
  std::vector<std::string> profiles{"manufacturer", "seed"};
  if (profile != "manufacturer" && profile != "seed") profiles.push_back(profile);  // e.g. datasheet
  for (const std::string& p : profiles) {
    PlannerConfig cfg;
    load_planner_config(default_planner_config(), &cfg, nullptr, p);
    cfg.traj.nlopt_max_time_s = 0.5;  // offline, as juggler-feasibility
    set_ball_radius(&cfg, ball_radius_m);
    apply_contact_flag(&cfg, contact);
    Planner planner(load_robot(robot, p, gripper), cfg);
    const EnvelopeEntry e = search_pattern(planner, balls);
    nlohmann::json j{{"exists", e.exists}, {"binding", e.binding}, {"blocked_by", e.blocked_by}};
    if (e.exists) j.update({{"apex_max_m", e.apex_m}, {"beat_s", e.beat_s}, {"dwell_s", e.dwell_s}});
    out[p] = j;
    if (p == "manufacturer")  // the same contact model for both profiles
      out["contact"] = cfg.contact == ContactModel::Windows ? "windows (finite finger speed)" : "instant";
    if (p == profile) {
      double dwell_s = 0;
      std::string why;
      const bool here = feasible_apex(planner, balls, height_m, EnvelopeOptions{}, &dwell_s, &why);
      out["height_feasible"] = here;
      out["why"] =
          here ? "inside the envelope (dwell " + std::to_string(dwell_s).substr(0, 5) + " s feasible)" : why;
    }
  }
  return out;
}

std::string envelope_line(const nlohmann::json& env) {
  auto profile = [&](const char* p) {
    const auto& e = env.at(p);
    char buf[256];
    if (e.at("exists").get<bool>())
      std::snprintf(buf, sizeof buf, "%s up to %.2f m (binding %s)", p, e.at("apex_max_m").get<double>(),
                    e.at("binding").get<std::string>().c_str());
    else
      std::snprintf(buf, sizeof buf, "%s none (%s)", p, e.at("blocked_by").get<std::string>().c_str());
    return std::string(buf);
  };
  char head[128];
  std::snprintf(head, sizeof head,
                "envelope, %d ball%s of %.0f mm, %s, gripper %s: ", env.at("balls").get<int>(),
                env.at("balls").get<int>() > 1 ? "s" : "", 2e3 * env.at("ball_radius_m").get<double>(),
                env.at("contact").get<std::string>().c_str(), env.at("gripper").get<std::string>().c_str());
  const bool here = env.at("height_feasible").get<bool>();
  char tail[96];
  std::snprintf(tail, sizeof tail, "; this run: %s profile, %.2f m %s",
                env.at("runs_under").get<std::string>().c_str(), env.at("height_m").get<double>(),
                here ? "inside" : "OUTSIDE: ");
  return head + profile("manufacturer") + "; " + profile("seed") + tail +
         (here ? "" : env.at("why").get<std::string>());
}

}  // namespace juggler::run
