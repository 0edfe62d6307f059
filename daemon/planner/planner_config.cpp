#include "daemon/planner/planner_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace juggler::planner {

namespace {
JointVector joints_deg(const ConfigNode& n) {
  const auto v = n.as_doubles(kNumJoints);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q(i) = v[i] * M_PI / 180.0;
  return q;
}
double positive(const ConfigNode& parent, const std::string& key, double def) {
  const double v = parent.get(key, def);
  if (!(v > 0) || !std::isfinite(v)) parent[key].fail("must be a positive number");
  return v;
}
}  // namespace

void apply_contact_flag(PlannerConfig* c, const std::string& contact) {
  if (contact == "instant")
    set_contact_model(c, ContactModel::Instant);
  else if (contact == "windows")
    set_contact_model(c, ContactModel::Windows);
  else if (!contact.empty())
    throw std::invalid_argument("--contact must be windows or instant, got '" + contact + "'");
}

void set_contact_model(PlannerConfig* c, ContactModel m) {
  c->contact = m;
  const int k = m == ContactModel::Instant ? 1 : 0;
  if (!c->postures[k][0].isZero() || !c->postures[k][1].isZero()) {
    c->q_throw = c->postures[k][0];
    c->q_catch = c->postures[k][1];
  }
  c->q_throw_several = c->several_postures[k][0];
  c->q_catch_several = c->several_postures[k][1];
  if (m == ContactModel::Instant) c->ik.tilt_weight = 0;  // the seed's method: translational Jacobian only
}

void set_ball_radius(PlannerConfig* c, double radius_m) {
  if (!(radius_m >= 0.005 && radius_m <= 0.05))
    throw std::invalid_argument("ball radius must be 5..50 mm, got " + std::to_string(radius_m) + " m");
  auto& g = c->gripper;
  const double shift_mm = 2000 * radius_m - g.ball_diameter_mm;
  c->ball_radius_m = radius_m;
  g.ball_diameter_mm = 2000 * radius_m;
  g.open_width_mm += shift_mm;
  g.grip_width_mm = std::max(0.0, g.grip_width_mm + shift_mm);
  if (g.open_width_mm > 110 || g.ball_diameter_mm + g.release_gap_mm > g.release_width_mm)
    throw std::invalid_argument("a ball of radius " + std::to_string(radius_m) +
                                " m leaves the fingers no room within the 110 mm stroke");
}

std::string default_planner_config() { return config_dir() + "/planner.yaml"; }

void load_planner_config(const std::string& path, PlannerConfig* c, ProcessConfig* p,
                         const std::string& profile_in) {
  auto root = ConfigNode::load_file(path).complete();  // a truncated file fails at start
  const std::vector<std::string> sections = {"process", "contact", "configurations", "ball",
                                             "pattern", "gripper", "optimiser",      "ik",
                                             "margins", "catch",   "tolerance",      "aim"};
  root.check_keys(sections);
  root.check_complete(sections);
  if (root.has("process") && p) {
    auto n = root["process"];
    n.check_keys({"robot",
                  "profile",
                  "ball_source",
                  "lcm_url",
                  "splice_lead_s",
                  "release_settle_s",
                  "max_future_s",
                  "max_age_s",
                  "max_ball_speed_mps",
                  "workspace_radius_m",
                  "status_period_s",
                  "launch_first_ball",
                  "launch_apex_m",
                  "launch_offset_m",
                  "relaunch_delay_s",
                  "refine_tolerance_m",
                  "refine_min_lead_s",
                  "refine_period_s",
                  "settle_sigma_m",
                  "settle_lead_s",
                  "settle_first_lead_s",
                  "release_prior_sigma",
                  "launch_prior_sigma"});
    for (const char* key : {"release_prior_sigma", "launch_prior_sigma"}) {
      if (!n.has(key)) continue;
      const auto o = n[key];
      Eigen::Vector4d& v =
          std::string(key) == "release_prior_sigma" ? p->release_prior_sigma : p->launch_prior_sigma;
      if (o.size() != 2 && o.size() != 4)
        o.fail("expected [position m, velocity m/s] or [m, m/s across (x, y), m, m/s along z] (0: off)");
      for (int k = 0; k < 4; ++k) v(k) = o.at(o.size() == 2 ? k % 2 : k).as_double();
      if (!(v.minCoeff() >= 0)) o.fail("must be >= 0 (0: off)");
    }
    p->settle_sigma_m = positive(n, "settle_sigma_m", p->settle_sigma_m);
    p->settle_first_lead_s = positive(n, "settle_first_lead_s", p->settle_first_lead_s);
    p->settle_lead_s = positive(n, "settle_lead_s", p->settle_lead_s);
    p->refine_tolerance_m = positive(n, "refine_tolerance_m", p->refine_tolerance_m);
    p->refine_min_lead_s = positive(n, "refine_min_lead_s", p->refine_min_lead_s);
    p->refine_period_s = positive(n, "refine_period_s", p->refine_period_s);
    p->relaunch_delay_s = positive(n, "relaunch_delay_s", p->relaunch_delay_s);
    p->robot = n.get("robot", p->robot);
    p->profile = n.get("profile", p->profile);
    p->ball_source = n.get("ball_source", p->ball_source);
    if (p->ball_source != "truth" && p->ball_source != "perception")
      n["ball_source"].fail("must be 'truth' or 'perception', got '" + p->ball_source + "'");
    p->lcm_url = n.get("lcm_url", p->lcm_url);
    p->splice_lead_s = positive(n, "splice_lead_s", p->splice_lead_s);
    p->release_settle_s = positive(n, "release_settle_s", p->release_settle_s);
    p->max_future_s = positive(n, "max_future_s", p->max_future_s);
    p->max_age_s = positive(n, "max_age_s", p->max_age_s);
    p->max_ball_speed_mps = positive(n, "max_ball_speed_mps", p->max_ball_speed_mps);
    p->workspace_radius_m = positive(n, "workspace_radius_m", p->workspace_radius_m);
    p->status_period_s = positive(n, "status_period_s", p->status_period_s);
    p->launch_first_ball = n.get("launch_first_ball", p->launch_first_ball);
    p->launch_apex_m = n.get("launch_apex_m", p->launch_apex_m);
    if (p->launch_apex_m < 0) n["launch_apex_m"].fail("must be >= 0 (0: the pattern apex)");
    if (n.has("launch_offset_m")) {
      const auto o = n["launch_offset_m"];
      if (o.size() != 3) o.fail("expected [x, y, z] in m");
      for (int k = 0; k < 3; ++k) p->launch_offset_m(k) = o.at(k).as_double();
      if (!(p->launch_offset_m.z() < 0))
        o.fail("z must be negative (the ball is launched from below the catch point)");
    }
  }
  if (!c) return;
  if (root.has("contact")) {
    const auto m = root["contact"].as_string();
    if (m == "windows") {
      c->contact = ContactModel::Windows;
    } else if (m == "instant") {
      c->contact = ContactModel::Instant;
    } else
      root["contact"].fail("must be 'windows' (finite finger speed) or 'instant' (the seed's model), got '" +
                           m + "'");
  }
  // comfortable configurations: per contact model (configurations.windows / .instant), optionally per
  // limit profile inside (configurations.<model>.<profile>)
  const std::string profile =
      profile_in.empty() ? (p ? p->profile : std::string("manufacturer")) : profile_in;
  auto cf = root["configurations"];
  cf.check_keys({"windows", "instant"});
  const char* models[2] = {"windows", "instant"};
  for (int m = 0; m < 2; ++m) {
    auto e = cf[models[m]];
    if (e.has(profile)) e = e[profile];
    e.check_keys({"throw_deg", "catch_deg", "several_balls", "manufacturer", "seed"});
    c->postures[m][0] = joints_deg(e["throw_deg"]);
    c->postures[m][1] = joints_deg(e["catch_deg"]);
    c->several_postures[m][0] = c->several_postures[m][1] = JointVector::Zero();
    if (e.has("several_balls")) {  // patterns of 2+ balls
      auto s = e["several_balls"];
      s.check_keys({"throw_deg", "catch_deg"});
      c->several_postures[m][0] = joints_deg(s["throw_deg"]);
      c->several_postures[m][1] = joints_deg(s["catch_deg"]);
      if (c->several_postures[m][0].isZero() && c->several_postures[m][1].isZero())
        s.fail("an all-zero posture means 'none': leave several_balls out instead");
    }
  }
  if (root.has("ball")) {
    auto n = root["ball"];
    n.check_keys({"radius_m", "mass_kg"});
    c->ball_radius_m = positive(n, "radius_m", c->ball_radius_m);
    c->ball_mass_kg = positive(n, "mass_kg", c->ball_mass_kg);
    c->gripper.ball_diameter_mm = 2000 * c->ball_radius_m;
  }
  if (root.has("pattern")) {
    auto n = root["pattern"];
    n.check_keys({"balls", "apex_m", "dwell_s"});
    c->pattern.balls = n.get("balls", c->pattern.balls);
    if (c->pattern.balls < 1 || c->pattern.balls > 4) n["balls"].fail("must be 1..4");
    c->pattern.apex_m = positive(n, "apex_m", c->pattern.apex_m);
    c->pattern.dwell_s = positive(n, "dwell_s", c->pattern.dwell_s);
  }
  if (root.has("gripper")) {
    auto n = root["gripper"];
    n.check_keys(
        {"open_width_mm", "release_width_mm", "grip_width_mm", "release_gap_mm", "force_n", "latency_s"});
    auto& g = c->gripper;
    g.open_width_mm = positive(n, "open_width_mm", g.open_width_mm);
    g.grip_width_mm = positive(n, "grip_width_mm", g.grip_width_mm);
    g.release_width_mm = positive(n, "release_width_mm", g.release_width_mm);
    if (g.release_width_mm < g.open_width_mm || g.release_width_mm > 110)
      n["release_width_mm"].fail("must be between open_width_mm and the 110 mm stroke");
    g.release_gap_mm = positive(n, "release_gap_mm", g.release_gap_mm);
    g.force_n = positive(n, "force_n", g.force_n);
    g.latency_s = n.get("latency_s", g.latency_s);
    if (g.open_width_mm <= g.ball_diameter_mm) n["open_width_mm"].fail("must exceed the ball diameter");
    if (g.open_width_mm > 110) n["open_width_mm"].fail("WSG 50 stroke is 0-110 mm");
  }
  if (root.has("optimiser")) {
    auto n = root["optimiser"];
    n.check_keys({"degree", "knot_spacing_s", "min_intervals", "w_length", "w_accel_s2", "repair", "solver",
                  "qp_max_iterations", "nlopt_max_evals", "nlopt_max_time_s", "torque_check_dt_s",
                  "min_free_s", "stop_durations_s"});
    auto& t = c->traj;
    t.degree = n.get("degree", t.degree);
    if (t.degree < 3 || t.degree > 7) n["degree"].fail("must be 3..7");
    t.knot_spacing_s = positive(n, "knot_spacing_s", t.knot_spacing_s);
    t.min_intervals = n.get("min_intervals", t.min_intervals);
    if (t.min_intervals < 1 || t.min_intervals > 100) n["min_intervals"].fail("must be 1..100");
    t.w_length = n.get("w_length", t.w_length);
    t.w_accel_s2 = n.get("w_accel_s2", t.w_accel_s2);
    t.repair = n.get("repair", t.repair);
    if (n.has("solver")) {
      const auto sv = n["solver"].as_string();
      if (sv == "qp")
        t.solver = HullSolver::Qp;
      else if (sv == "slsqp")
        t.solver = HullSolver::Slsqp;
      else
        n["solver"].fail("must be 'qp' (dual active-set QP) or 'slsqp' (NLopt), got '" + sv + "'");
    }
    t.qp_max_iterations = n.get("qp_max_iterations", t.qp_max_iterations);
    if (t.qp_max_iterations < 1) n["qp_max_iterations"].fail("must be >= 1");
    t.nlopt_max_evals = n.get("nlopt_max_evals", t.nlopt_max_evals);
    t.nlopt_max_time_s = positive(n, "nlopt_max_time_s", t.nlopt_max_time_s);
    c->torque_check_dt_s = positive(n, "torque_check_dt_s", c->torque_check_dt_s);
    c->min_free_s = positive(n, "min_free_s", c->min_free_s);
    if (n.has("stop_durations_s")) c->stop_durations_s = n["stop_durations_s"].as_doubles();
  }
  if (root.has("ik")) {
    auto n = root["ik"];
    n.check_keys({"null_gain", "tilt_weight", "max_iterations"});
    c->ik.null_gain = n.get("null_gain", c->ik.null_gain);
    c->ik.tilt_weight = n.get("tilt_weight", c->ik.tilt_weight);
    c->ik.max_iterations = n.get("max_iterations", c->ik.max_iterations);
  }
  if (root.has("margins")) {
    auto n = root["margins"];
    n.check_keys({"velocity_scale", "acceleration_scale", "torque_scale", "range_margin_deg",
                  "separation_margin_m", "floor_clearance_m"});
    c->floor_clearance_m = n.get("floor_clearance_m", c->floor_clearance_m);
    c->velocity_scale = positive(n, "velocity_scale", c->velocity_scale);
    c->acceleration_scale = positive(n, "acceleration_scale", c->acceleration_scale);
    c->torque_scale = positive(n, "torque_scale", c->torque_scale);
    for (const char* k : {"velocity_scale", "acceleration_scale", "torque_scale"})
      if (n.get(k, 0.5) > 1) n[k].fail("must be <= 1 (a share of the profile's limit)");
    c->range_margin_rad = n.get("range_margin_deg", c->range_margin_rad * 180 / M_PI) * M_PI / 180;
    c->ik.range_margin_rad = c->range_margin_rad;
    c->separation_margin_m = n.get("separation_margin_m", c->separation_margin_m);
  }
  if (root.has("catch")) {
    auto n = root["catch"];
    n.check_keys({"window_s", "candidates", "accept_ratio"});
    c->accept_ratio = n.get("accept_ratio", c->accept_ratio);
    c->catch_window_s = n.get("window_s", c->catch_window_s);
    c->catch_candidates = n.get("candidates", c->catch_candidates);
  }
  if (root.has("aim")) {
    auto n = root["aim"];
    n.check_keys({"gain", "max_mps", "centre_max_mm"});
    c->aim_gain = n.get("gain", c->aim_gain);
    if (!(c->aim_gain >= 0 && c->aim_gain <= 1)) n["gain"].fail("must be in [0, 1] (0: no aim correction)");
    c->aim_max_mps = positive(n, "max_mps", c->aim_max_mps);
    c->aim_centre_max_m = 1e-3 * n.get("centre_max_mm", 1e3 * c->aim_centre_max_m);
    if (!(c->aim_centre_max_m >= 0 && c->aim_centre_max_m <= 0.05))
      n["centre_max_mm"].fail("must be in [0, 50] mm (0: off)");
  }
  if (root.has("tolerance")) {
    auto n = root["tolerance"];
    n.check_keys({"catch_box_mm", "box_share", "accel_share", "release_decel_mps2", "release_box_mps2",
                  "clear_s", "release_free_ms"});
    c->accel_share = n.get("accel_share", c->accel_share);
    if (!(c->accel_share > 0 && c->accel_share <= 1)) n["accel_share"].fail("must be in (0, 1]");
    c->box_share = n.get("box_share", c->box_share);
    if (!(c->box_share > 0 && c->box_share <= 1)) n["box_share"].fail("must be in (0, 1]");
    auto three_positive = [&](const char* k) {
      const auto v = n[k].as_doubles(3);
      for (double x : v)
        if (!(x > 0) || !std::isfinite(x)) n[k].fail("must be three positive numbers");
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    if (n.has("catch_box_mm")) c->catch_box_m = 1e-3 * three_positive("catch_box_mm");
    if (n.has("release_box_mps2")) c->release_box_mps2 = three_positive("release_box_mps2");
    c->release_decel_mps2 = n.get("release_decel_mps2", c->release_decel_mps2);
    if (!(c->release_decel_mps2 >= 0)) n["release_decel_mps2"].fail("must be >= 0");
    c->release_free_s = 1e-3 * n.get("release_free_ms", 1e3 * c->release_free_s);
    if (!(c->release_free_s >= 0 && c->release_free_s < 0.2))
      n["release_free_ms"].fail("must be in [0, 200) ms");
    c->clear_s = n.get("clear_s", c->clear_s);
    if (!(c->clear_s >= 0)) n["clear_s"].fail("must be >= 0");
  }
  set_contact_model(c, c->contact);
}

}  // namespace juggler::planner
