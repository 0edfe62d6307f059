// juggler-feasibility: prints the juggling envelope of a robot and limit profile (table, or --json).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "daemon/planner/feasibility.hpp"
#include "daemon/planner/planner_config.hpp"

using namespace juggler;
using namespace juggler::planner;

int main(int argc, char** argv) {
  CLI::App app{"juggler-feasibility: the juggling envelope (highest one-ball throw, 2-4 ball patterns)"};
  std::string robot = "iiwa7", profile = "manufacturer", gripper = "wsg50", config = default_planner_config();
  double ball_radius = 0;
  bool json = false, search = false;
  std::string contact;
  int max_balls = 4;
  EnvelopeOptions eo;
  app.add_option("--robot", robot, "iiwa7 | iiwa14 (or a robot .yaml)");
  app.add_option("--profile", profile, "manufacturer | seed");
  app.add_option("--gripper", gripper, "gripper profile: wsg50 | seed | ideal");
  app.add_option("--ball-radius", ball_radius, "[m] ball radius (default: the configuration's)");
  app.add_option("--config", config, "planner configuration");
  app.add_option("--max-balls", max_balls, "1..4");
  app.add_option("--apex-step", eo.apex_step_m, "[m] apex grid step");
  app.add_option("--dwell-step", eo.dwell_step_s, "[s] dwell grid step");
  app.add_flag("--search-configs", search,
               "replace the configured throw/catch postures by the helper's search");
  app.add_option("--contact", contact, "windows (finite finger speed, default) | instant (the seed's model)");
  bool scan = false;
  double floor_m = NAN;
  app.add_option(
      "--floor-clearance", floor_m,
      "[m] keep every link this far above the floor (overrides margins.floor_clearance_m; < 0: off)");
  app.add_flag(
      "--scan-postures", scan,
      "scan throw/catch postures (joint 2 30..90 deg, joint 4 -100..0, gripper tilt -20..20) for one ball, "
      "with the configured floor clearance margin, and print the best");
  bool accel_bound = false;
  app.add_flag("--acceleration-bound", accel_bound,
               "print, per joint, the most the profile's torque can accelerate it on its own inertia in any "
               "sampled configuration (max_q tau_max / M_ii; the datasheet profile's acceleration limits)");
  app.add_flag("--json", json, "one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    PlannerConfig cfg;
    load_planner_config(config, &cfg, nullptr, profile);
    apply_contact_flag(&cfg, contact);
    if (std::isfinite(floor_m)) cfg.floor_clearance_m = floor_m;
    if (ball_radius > 0) set_ball_radius(&cfg, ball_radius);
    cfg.traj.nlopt_max_time_s = 0.5;  // offline: limited by evaluations, not by the real-time budget
    const auto desc = load_robot(robot, profile, gripper);
    if (accel_bound) {
      const JointVector a = torque_acceleration_bound(desc, 200000);
      std::printf(
          "%s, profile %s: max_q tau_max,i / M_ii(q) in q = 0 and 200000 sampled configurations [rad/s^2]:\n "
          " [",
          desc.name.c_str(), profile.c_str());
      for (int i = 0; i < kNumJoints; ++i) std::printf("%s%.0f", i ? ", " : "", a(i));
      std::printf("]\n");
      return 0;
    }
    if (search) {
      Arm arm(desc, cfg.ik);
      const Eigen::Vector3d up(0, 0, 1);
      cfg.q_throw = arm.search_configuration(cfg.q_throw, up, up);
      cfg.q_catch = arm.search_configuration(cfg.q_catch, up, up, 400, 2);
      cfg.q_throw_several = cfg.q_catch_several = JointVector::Zero();
    }
    if (scan) {
      EnvelopeOptions so = eo;
      so.extra_heights_m.clear();
      so.apex_max_m = 1.0;
      const double offset = (cfg.q_catch(0) - cfg.q_throw(0)) * 180 / M_PI;
      const auto rs = scan_postures(desc, cfg, 1, {30, 45, 60, 75, 90}, {-100, -80, -60, -40, -20, 0},
                                    {-20, 0, 20}, offset, so);
      std::printf(
          "posture scan (%zu postures, floor clearance %s, %.0f deg lateral offset), best first:\n",
          rs.size(),
          cfg.floor_clearance_m < 0 ? "not enforced" : (std::to_string(cfg.floor_clearance_m) + " m").c_str(),
          offset);
      std::printf("%-6s %-6s %-6s %-7s %-8s %-8s %s\n", "q2", "q4", "tilt", "apex_m", "dwell_s", "beat_s",
                  "binding / blocked by");
      for (const auto& r : rs)
        std::printf("%-6.0f %-6.0f %-6.0f %-7.2f %-8.3f %-8.3f %s\n", r.q2_deg, r.q4_deg, r.tilt_deg,
                    r.envelope.apex_m, r.envelope.dwell_s, r.envelope.beat_s,
                    (r.envelope.exists ? r.envelope.binding : r.envelope.blocked_by).c_str());
      return 0;
    }
    Planner pl(desc, cfg);
    nlohmann::json out;
    out["robot"] = desc.name;
    out["model"] = desc.model;
    out["profile"] = profile;
    out["gripper"] = gripper;
    out["ball_radius_m"] = cfg.ball_radius_m;
    out["catch_window_s"] = pl.config().gripper.close_window_s();
    out["contact"] = cfg.contact == ContactModel::Instant ? "instant" : "windows";
    int bj = -1;
    const double vmax = pl.arm().max_speed_along(cfg.q_throw, Eigen::Vector3d::UnitZ(), &bj);
    out["throw_pose_max_up_speed_mps"] = vmax;
    out["throw_pose_speed_binding"] = "velocity joint " + std::to_string(bj + 1);
    // why patterns of several balls are out of reach: what the joints' accelerations give the hand at best
    const double tilt = 30 * M_PI / 180;
    const auto cap = vertical_accel_capacity(pl.arm(), pl.limits(), tilt, 50000);
    out["hand_vertical_accel_capacity_mps2"] = {{"gripper_within_30deg_of_up", cap.gripper_up_mps2},
                                                {"any_posture", cap.any_mps2},
                                                {"samples", cap.samples}};
    const auto t0 = std::chrono::steady_clock::now();
    nlohmann::json entries = nlohmann::json::array();
    std::vector<EnvelopeEntry> es;
    for (int b = 1; b <= max_balls; ++b) {
      auto e = search_pattern(pl, b, eo);
      es.push_back(e);
      nlohmann::json j{{"balls", b},
                       {"exists", e.exists},
                       {"apex_m", e.apex_m},
                       {"beat_s", e.beat_s},
                       {"dwell_s", e.dwell_s},
                       {"flight_s", e.flight_s},
                       {"throw_speed_mps", e.throw_speed_mps},
                       {"binding", e.binding},
                       {"blocked_by", e.blocked_by},
                       {"empty_phase_accel_at_least_mps2", b * kGravity}};
      if (b == 1) {
        nlohmann::json seed;
        for (auto& [h, ok] : e.heights)
          if (h == 0.2 || h == 0.75 || h == 2.0) seed[std::to_string(h).substr(0, 4)] = ok;
        j["seed_heights_feasible"] = seed;
      }
      entries.push_back(j);
    }
    out["patterns"] = entries;
    out["search_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (json) {
      std::cout << out.dump() << std::endl;
      return 0;
    }
    std::printf("contact model: %s; gripper %s (catch window %.1f ms); balls of %.0f mm\n",
                out["contact"].get<std::string>().c_str(), gripper.c_str(),
                1e3 * pl.config().gripper.close_window_s(), 2e3 * cfg.ball_radius_m);
    std::printf("%s (%s), profile %s; throw pose: up to %.2f m/s upward hand speed (%s)\n",
                desc.model.c_str(), desc.name.c_str(), profile.c_str(), vmax,
                out["throw_pose_speed_binding"].get<std::string>().c_str());
    std::printf("%-6s %-7s %-8s %-8s %-8s %-9s %-10s %-28s %s\n", "balls", "exists", "apex_m", "beat_s",
                "dwell_s", "flight_s", "v_throw", "binding (at best)", "blocked above by");
    for (const auto& e : es)
      std::printf("%-6d %-7s %-8.2f %-8.3f %-8.3f %-9.3f %-10.2f %-28s %s\n", e.balls,
                  e.exists ? "yes" : "no", e.apex_m, e.beat_s, e.dwell_s, e.flight_s, e.throw_speed_mps,
                  e.binding.c_str(), e.blocked_by.c_str());
    std::printf("seed one-ball heights:");
    for (auto& [h, ok] : es[0].heights)
      if (h == 0.2 || h == 0.75 || h == 2.0) std::printf("  %.2f m %s", h, ok ? "feasible" : "INFEASIBLE");
    std::printf(
        "\nhand vertical acceleration capacity (sum_i |J_z,i| qdd_max,i over %d sampled postures): %.1f "
        "m/s^2 "
        "with the gripper within 30 deg of up, %.1f m/s^2 in any posture\n",
        cap.samples, cap.gripper_up_mps2, cap.any_mps2);
    std::printf("an N-ball one-hand pattern turns the throw speed around in its empty phase: at least N g =");
    for (int b = 1; b <= max_balls; ++b) std::printf(" %.1f", b * kGravity);
    std::printf(" m/s^2 (N = 1..%d)", max_balls);
    for (int b = 2; b <= max_balls; ++b)
      if (b * kGravity > cap.gripper_up_mps2) {
        std::printf("; %d+ balls exceed a catching hand's capacity", b);
        break;
      }
    std::printf("\n(search %.1f s)\n", out["search_s"].get<double>());
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "juggler-feasibility: %s\n", ex.what());
    return 1;
  }
  return 0;
}
