#include "daemon/controller/controller_config.hpp"

namespace juggler::controller {
namespace {

JointVector joints(const ConfigNode& n) {
  const auto v = n.as_doubles(kNumJoints);
  JointVector out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (v[i] < 0)
      n.fail("expected non-negative values, found " + std::to_string(v[i]) + " at " + std::to_string(i));
    out(i) = v[i];
  }
  return out;
}

double positive(const ConfigNode& parent, const std::string& key, double def, bool allow_zero = false) {
  const double v = parent.get(key, def);
  if (v < 0 || (!allow_zero && v == 0))
    parent[key].fail("expected a positive number, found " + std::to_string(v));
  return v;
}

}  // namespace

ControllerConfig load_controller_config(const ConfigNode& root) {
  ControllerConfig c;
  const std::vector<std::string> sections = {"robot",      "profile",  "period_us", "gains",  "dynamics",
                                             "tolerances", "timeouts", "stop",      "faults", "status",
                                             "realtime",   "lcm",      "gripper"};
  root.check_keys(sections);
  root.check_complete(sections);
  c.robot = root.get("robot", c.robot);
  c.profile = root.get("profile", c.profile);
  c.period_us = positive(root, "period_us", c.period_us);
  if (root.has("gains")) {
    const auto g = root["gains"];
    g.check_keys({"kp_nm_per_rad", "kd_nms_per_rad"});
    if (g.has("kp_nm_per_rad")) c.kp = joints(g["kp_nm_per_rad"]);
    if (g.has("kd_nms_per_rad")) c.kd = joints(g["kd_nms_per_rad"]);
  }
  if (root.has("dynamics")) {
    const auto d = root["dynamics"];
    d.check_keys({"robot_compensates_gravity", "evaluate_at", "held_mass_kg", "held_radius_m",
                  "robot_damping_nms_per_rad", "robot_damping_ratio", "robot_stiffness_nm_per_rad"});
    if (d.has("robot_damping_nms_per_rad")) c.robot_damping = joints(d["robot_damping_nms_per_rad"]);
    if (d.has("robot_damping_ratio") != d.has("robot_stiffness_nm_per_rad"))
      d.fail("robot_damping_ratio and robot_stiffness_nm_per_rad go together");
    if (d.has("robot_damping_ratio")) {
      if (d.has("robot_damping_nms_per_rad"))
        d.fail("robot_damping_nms_per_rad or robot_damping_ratio with robot_stiffness_nm_per_rad, not both");
      c.robot_damping_ratio = positive(d, "robot_damping_ratio", 0.0);
      if (c.robot_damping_ratio > 2) d["robot_damping_ratio"].fail("must be in (0, 2]");
      c.robot_stiffness = joints(d["robot_stiffness_nm_per_rad"]);
    }
    c.robot_compensates_gravity = d.get("robot_compensates_gravity", c.robot_compensates_gravity);
    const auto at = d.get("evaluate_at", "measured");
    if (at != "measured" && at != "desired")
      d["evaluate_at"].fail("expected 'measured' or 'desired', found '" + at + "'");
    c.dynamics_at_measured = at == "measured";
    c.held_mass_kg = positive(d, "held_mass_kg", c.held_mass_kg, true);
    c.held_radius_m = positive(d, "held_radius_m", c.held_radius_m);
  }
  if (root.has("tolerances")) {
    const auto t = root["tolerances"];
    t.check_keys({"splice_position_rad", "splice_velocity_rad_s", "splice_acceleration_rad_s2",
                  "range_margin_rad", "limit_tolerance", "tracking_error_fault_rad"});
    c.tracking_error_fault_rad = positive(t, "tracking_error_fault_rad", c.tracking_error_fault_rad);
    // a safety knob: above 0.2 rad (11 deg) a robot that does not follow is no longer caught in time
    if (c.tracking_error_fault_rad > 0.2) t["tracking_error_fault_rad"].fail("must be in (0, 0.2] rad");
    c.splice_position_rad = positive(t, "splice_position_rad", c.splice_position_rad);
    c.splice_velocity_rad_s = positive(t, "splice_velocity_rad_s", c.splice_velocity_rad_s);
    c.splice_acceleration_rad_s2 = positive(t, "splice_acceleration_rad_s2", c.splice_acceleration_rad_s2);
    c.range_margin_rad = positive(t, "range_margin_rad", c.range_margin_rad, true);
    c.limit_tolerance = positive(t, "limit_tolerance", c.limit_tolerance, true);
    // a safety knob: a plan may pass the profile by at most 10 % (0, the shipped value: never loosen a limit)
    if (c.limit_tolerance > 0.1) t["limit_tolerance"].fail("must be in [0, 0.1]");
  }
  if (root.has("timeouts")) {
    const auto t = root["timeouts"];
    t.check_keys(
        {"status_ms", "plan_stale_s", "plan_max_past_s", "plan_max_future_s", "first_command_after_s"});
    c.first_command_after_s = positive(t, "first_command_after_s", c.first_command_after_s, true);
    // the driver's start guard is 0.25 s: below it the first command makes the driver exit
    if (c.first_command_after_s < 0.3 || c.first_command_after_s > 10)
      t["first_command_after_s"].fail("must be in [0.3, 10] s (drake-iiwa-driver's start guard is 0.25 s)");
    c.status_timeout_ms = positive(t, "status_ms", c.status_timeout_ms);
    c.plan_stale_s = positive(t, "plan_stale_s", c.plan_stale_s, true);
    c.plan_max_past_s = positive(t, "plan_max_past_s", c.plan_max_past_s, true);
    c.plan_max_future_s = positive(t, "plan_max_future_s", c.plan_max_future_s);
  }
  if (root.has("stop")) {
    const auto s = root["stop"];
    s.check_keys({"acceleration_fraction", "min_duration_s"});
    c.stop_acceleration_fraction = positive(s, "acceleration_fraction", c.stop_acceleration_fraction);
    if (c.stop_acceleration_fraction > 1) s["acceleration_fraction"].fail("expected a fraction in (0, 1]");
    c.stop_min_duration_s = positive(s, "min_duration_s", c.stop_min_duration_s);
  }
  if (root.has("faults")) {
    const auto f = root["faults"];
    f.check_keys({"history_cycles", "dump_dir", "dump_interval_s"});
    c.fault_history_cycles = f.get("history_cycles", c.fault_history_cycles);
    if (c.fault_history_cycles < 1 || c.fault_history_cycles > 100000)
      f["history_cycles"].fail("expected 1..100000");
    c.fault_dump_dir = f.get("dump_dir", c.fault_dump_dir);
    c.fault_dump_interval_s = f.get("dump_interval_s", c.fault_dump_interval_s);
    if (!(c.fault_dump_interval_s >= 0 && c.fault_dump_interval_s <= 3600))
      f["dump_interval_s"].fail("expected 0..3600 s");
  }
  if (root.has("status")) {
    const auto s = root["status"];
    s.check_keys({"rate_hz"});
    c.status_rate_hz = s.get("rate_hz", c.status_rate_hz);
    if (c.status_rate_hz < 1 || c.status_rate_hz > 1000) s["rate_hz"].fail("expected 1..1000 Hz");
  }
  if (root.has("realtime")) {
    const auto r = root["realtime"];
    r.check_keys({"priority", "cpu", "lock_memory"});
    c.rt_priority = r.get("priority", c.rt_priority);
    if (c.rt_priority < 1 || c.rt_priority > 99) r["priority"].fail("expected 1..99");
    c.rt_cpu = r.get("cpu", c.rt_cpu);
    c.rt_lock_memory = r.get("lock_memory", c.rt_lock_memory);
  }
  if (root.has("gripper")) c.gripper = load_gripper_driver_config(root["gripper"]);
  if (root.has("lcm")) {
    const auto l = root["lcm"];
    l.check_keys({"url"});
    c.lcm_url = l.get("url", c.lcm_url);
  }
  return c;
}

ControllerConfig load_controller_config_file(const std::string& path) {
  const std::string file = path.empty() ? config_dir() + "/controller.yaml" : path;
  return load_controller_config(ConfigNode::load_file(file).complete());
}

}  // namespace juggler::controller
