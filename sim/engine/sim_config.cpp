#include "sim/engine/sim_config.hpp"

#include <cmath>

namespace juggler::sim {
namespace {

JointVector joints(const ConfigNode& n, double scale = 1.0, bool nonneg = true) {
  auto v = n.as_doubles(kNumJoints);
  JointVector out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(v[i])) n.at(i).fail("must be finite");
    if (nonneg && v[i] < 0) n.at(i).fail("must be >= 0");
    out(i) = v[i] * scale;
  }
  return out;
}

double positive(const ConfigNode& n) {
  const double v = n.as_double();
  if (!(v > 0) || !std::isfinite(v)) n.fail("must be a positive number");
  return v;
}

void load_fri(const ConfigNode& f, FriConfig& c) {
  f.check_keys({"command_timeout_ms", "start_guard_s", "steady_commands", "stiffness_nm_rad",
                "damping_nms_rad", "position_stiffness_nm_rad", "position_damping_nms_rad",
                "speed_fault_factor", "position_margin_rad", "command_max_age_ms"});
  c.command_timeout_ms = positive(f["command_timeout_ms"]);
  c.start_guard_s = f["start_guard_s"].as_double();
  if (c.start_guard_s < 0) f["start_guard_s"].fail("must be >= 0");
  c.steady_commands = f["steady_commands"].as_int();
  if (c.steady_commands < 1) f["steady_commands"].fail("must be >= 1");
  c.stiffness_nm_rad = joints(f["stiffness_nm_rad"]);
  c.damping_nms_rad = joints(f["damping_nms_rad"]);
  c.position_stiffness_nm_rad = joints(f["position_stiffness_nm_rad"]);
  c.position_damping_nms_rad = joints(f["position_damping_nms_rad"]);
  c.speed_fault_factor = positive(f["speed_fault_factor"]);
  // a safety knob: below 1 the arm faults within its own profile, above 2 the fault no longer protects it
  if (c.speed_fault_factor < 1 || c.speed_fault_factor > 2) f["speed_fault_factor"].fail("must be in [1, 2]");
  c.position_margin_rad = f.get("position_margin_rad", 0.0);
  c.command_max_age_ms = f.get("command_max_age_ms", 10.0);
  if (!(c.command_max_age_ms > 0) || !std::isfinite(c.command_max_age_ms))
    f["command_max_age_ms"].fail("must be a positive number of milliseconds");
}

void load_driver(const ConfigNode& n, IiwaDriverConfig& c) {
  n.check_keys({"model", "app", "start_command_guard_s", "command_expire_s", "ext_trq_limit_nm",
                "restart_fri", "clock_sync_samples", "host_clock_offset_s", "velocity_cutoff_hz",
                "hold_kp_nm_rad", "hold_kd_nms_rad"});
  if (n.has("hold_kp_nm_rad")) c.hold_kp = joints(n["hold_kp_nm_rad"]);
  if (n.has("hold_kd_nms_rad")) c.hold_kd = joints(n["hold_kd_nms_rad"]);
  const std::string model = n["model"].as_string();
  if (!parse_driver_model(model, c.model))
    n["model"].fail("expected 'ideal' or 'drake_iiwa_driver', found '" + model + "'");
  const std::string app = n.get("app", std::string("torque_only"));
  if (!parse_app(app, c.app))
    n["app"].fail("expected 'torque_only', 'torque' or 'position', found '" + app + "'");
  c.start_command_guard_s = n.get("start_command_guard_s", c.start_command_guard_s);
  if (!(c.start_command_guard_s >= 0 && c.start_command_guard_s <= 10))
    n["start_command_guard_s"].fail("must be in [0, 10] s");
  c.command_expire_s = n.get("command_expire_s", c.command_expire_s);
  if (!(c.command_expire_s > 0 && c.command_expire_s <= 1)) n["command_expire_s"].fail("must be in (0, 1] s");
  if (n.has("ext_trq_limit_nm")) {
    c.ext_torque_limit_nm = joints(n["ext_trq_limit_nm"]);
    for (int i = 0; i < kNumJoints; ++i)
      if (!(c.ext_torque_limit_nm(i) > 0 && c.ext_torque_limit_nm(i) <= 320))
        n["ext_trq_limit_nm"].at(i).fail("must be in (0, 320] Nm (the driver asserts a positive limit)");
  }
  c.restart_fri = n.get("restart_fri", c.restart_fri);
  c.clock_sync_samples = n.get("clock_sync_samples", c.clock_sync_samples);
  if (c.clock_sync_samples < 1 || c.clock_sync_samples > 100000)
    n["clock_sync_samples"].fail("must be in [1, 100000]");
  const double offset_s = n.get("host_clock_offset_s", 0.0);
  if (!(offset_s >= 0 && offset_s < 4e9))
    n["host_clock_offset_s"].fail("must be in [0, 4e9) s (epoch seconds fit)");
  c.host_clock_offset_us = static_cast<int64_t>(std::llround(offset_s * 1e6));
  c.velocity_cutoff_hz = n.get("velocity_cutoff_hz", c.velocity_cutoff_hz);
  if (!(c.velocity_cutoff_hz > 0 && c.velocity_cutoff_hz <= 1000))
    n["velocity_cutoff_hz"].fail("must be in (0, 1000] Hz");
}

void load_wsg_driver(const ConfigNode& n, WsgDriverConfig& c) {
  n.check_keys({"model", "loop_ms", "gripper_update_ms", "force_deadband_n", "base_offset_mm", "max_force_n",
                "home_at_start", "home_timeout_s", "home_settle_ms", "home_rest_speed_mm_s", "home_force_n",
                "speed_from_pushes", "speed_resolution_mm_s"});
  const std::string model = n["model"].as_string();
  if (!parse_wsg_driver_model(model, c.model))
    n["model"].fail("expected 'ideal' or 'drake_schunk_driver', found '" + model + "'");
  auto ms = [&](const char* key, int64_t def_us, double lo, double hi) {
    const double v = n.get(key, def_us * 1e-3);
    if (!(v >= lo && v <= hi))
      n[key].fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] ms");
    return static_cast<int64_t>(std::llround(v * 1e3));
  };
  c.loop_period_us = ms("loop_ms", c.loop_period_us, 1, 1000);  // usleep(50000) stock; a pass needs a period
  c.gripper_update_period_us = ms("gripper_update_ms", c.gripper_update_period_us, 0, 1000);  // 0: every step
  c.home_settle_us = ms("home_settle_ms", c.home_settle_us, 0, 10000);
  c.force_deadband_n = n.get("force_deadband_n", c.force_deadband_n);
  if (!(c.force_deadband_n >= 0 && c.force_deadband_n <= 80))
    n["force_deadband_n"].fail("must be in [0, 80] N");
  c.base_offset_mm = n.get("base_offset_mm", c.base_offset_mm);
  if (!(c.base_offset_mm >= 0 && c.base_offset_mm <= 50)) n["base_offset_mm"].fail("must be in [0, 50] mm");
  c.max_force_n = n.get("max_force_n", c.max_force_n);
  if (!(c.max_force_n >= 5 && c.max_force_n <= 200)) n["max_force_n"].fail("must be in [5, 200] N");
  c.home_at_start = n.get("home_at_start", c.home_at_start);
  const double timeout_s = n.get("home_timeout_s", c.home_timeout_us * 1e-6);
  if (!(timeout_s > 0 && timeout_s <= 60)) n["home_timeout_s"].fail("must be in (0, 60] s");
  c.home_timeout_us = static_cast<int64_t>(std::llround(timeout_s * 1e6));
  c.home_rest_speed_mm_s = n.get("home_rest_speed_mm_s", c.home_rest_speed_mm_s);
  if (!(c.home_rest_speed_mm_s > 0 && c.home_rest_speed_mm_s <= 100))
    n["home_rest_speed_mm_s"].fail("must be in (0, 100] mm/s");
  c.home_force_n = n.get("home_force_n", c.home_force_n);
  if (!(c.home_force_n >= 5 && c.home_force_n <= 80))
    n["home_force_n"].fail("must be in [5, 80] N (the WSG 50's grip force)");
  c.speed_from_pushes = n.get("speed_from_pushes", c.speed_from_pushes);
  c.speed_resolution_mm_s = n.get("speed_resolution_mm_s", c.speed_resolution_mm_s);
  if (!(c.speed_resolution_mm_s >= 0 && c.speed_resolution_mm_s <= 10))
    n["speed_resolution_mm_s"].fail("must be in [0, 10] mm/s");
}

void load_clock(const ConfigNode& n, ClockConfig& c) {
  n.check_keys({"mode", "period_us", "wsg_status_period_us", "lockstep_timeout_s", "lockstep_drop_after",
                "participants", "duration_s", "realtime_priority", "realtime_step_margin_us"});
  const std::string mode = n["mode"].as_string();
  if (mode != "lockstep" && mode != "realtime")
    n["mode"].fail("expected 'lockstep' or 'realtime', found '" + mode + "'");
  c.lockstep = mode == "lockstep";
  c.period_us = n["period_us"].as_int();
  c.wsg_status_period_us = n.get("wsg_status_period_us", static_cast<int>(c.wsg_status_period_us));
  if (c.wsg_status_period_us <= 0) n["wsg_status_period_us"].fail("must be positive");
  c.lockstep_timeout_s = positive(n["lockstep_timeout_s"]);
  c.lockstep_drop_after = n["lockstep_drop_after"].as_int();
  if (c.lockstep_drop_after < 1) n["lockstep_drop_after"].fail("must be >= 1");
  c.participants.clear();
  auto p = n["participants"];
  if (!p.is_sequence()) p.fail("expected a list of participant names");
  for (std::size_t i = 0; i < p.size(); ++i) c.participants.push_back(p.at(i).as_string());
  c.duration_s = n["duration_s"].as_double();
  if (c.duration_s < 0) n["duration_s"].fail("must be >= 0");
  c.realtime_priority = n.get("realtime_priority", c.realtime_priority);
  if (c.realtime_priority < 1 || c.realtime_priority > 99) n["realtime_priority"].fail("expected 1..99");
  c.realtime_step_margin_us = n.get("realtime_step_margin_us", static_cast<int>(c.realtime_step_margin_us));
  if (c.realtime_step_margin_us < 0 || c.realtime_step_margin_us >= c.period_us)
    n["realtime_step_margin_us"].fail("must be in [0, period_us)");
}

CameraSpec load_camera(const ConfigNode& n) {
  n.check_keys({"name", "pos", "lookat", "fovy_deg", "width", "height", "rate_hz"});
  CameraSpec c;
  c.name = n["name"].as_string();
  c.pos = n["pos"].as_vec3();
  c.lookat = n["lookat"].as_vec3();
  c.fovy_deg = n["fovy_deg"].as_double();
  c.width = n["width"].as_int();
  c.height = n["height"].as_int();
  c.rate_hz = n.get("rate_hz", c.rate_hz);
  return c;
}

}  // namespace

SimConfig load_sim_config(const ConfigNode& root) {
  root.check_keys({"robot", "profile", "initial_q_deg", "seed", "lcm_url", "timestep_s",
                   "contact_timeconst_s", "floor", "clock", "fri", "driver", "wsg", "wsg_driver", "balls",
                   "launcher", "events", "cameras", "faults"});
  SimConfig c;
  c.robot_name = root["robot"].as_string();
  c.profile = root["profile"].as_string();
  c.initial_q_rad = joints(root["initial_q_deg"], M_PI / 180.0, false);
  const int seed = root["seed"].as_int();
  if (seed < 0) root["seed"].fail("must be >= 0");
  c.seed = static_cast<uint64_t>(seed);
  c.lcm_url = root.get("lcm_url", "");
  c.model.timestep_s = positive(root["timestep_s"]);
  c.model.contact_timeconst_s = positive(root["contact_timeconst_s"]);
  c.model.floor = root.get("floor", true);
  load_clock(root["clock"], c.clock);
  load_fri(root["fri"], c.fri);
  if (root.has("driver")) load_driver(root["driver"], c.driver);
  if (root.has("wsg_driver")) load_wsg_driver(root["wsg_driver"], c.wsg_driver);

  auto w = root["wsg"];
  w.check_keys({"initial_opening_mm", "initial_force_n"});
  c.wsg.initial_opening_mm = w["initial_opening_mm"].as_double();
  c.wsg.initial_force_n = positive(w["initial_force_n"]);

  auto b = root["balls"];
  b.check_keys({"count", "radius_m", "mass_kg", "restitution", "friction"});
  c.model.balls.count = b["count"].as_int();
  c.model.balls.radius_m = positive(b["radius_m"]);
  c.model.balls.mass_kg = positive(b["mass_kg"]);
  c.model.balls.restitution = positive(b["restitution"]);
  c.model.balls.friction = b["friction"].as_double();

  auto l = root["launcher"];
  l.check_keys({"position", "flight_time_s", "noise_mps"});
  c.launcher.position = l["position"].as_vec3();
  c.launcher.flight_time_s = positive(l["flight_time_s"]);
  c.launcher.noise_mps = l["noise_mps"].as_double();
  if (c.launcher.noise_mps < 0) l["noise_mps"].fail("must be >= 0");

  if (root.has("events")) {
    auto e = root["events"];
    e.check_keys({"catch_ms", "release_ms", "catch_speed_mps", "contact_hold_ms"});
    c.events.contact_hold_ms = e.get("contact_hold_ms", c.events.contact_hold_ms);
    if (!(c.events.contact_hold_ms >= 0 && c.events.contact_hold_ms < c.events.release_ms))
      e["contact_hold_ms"].fail("must be in [0, release_ms) ms");
    c.events.catch_ms = e.get("catch_ms", c.events.catch_ms);
    c.events.release_ms = e.get("release_ms", c.events.release_ms);
    c.events.catch_speed_mps = e.get("catch_speed_mps", c.events.catch_speed_mps);
  }
  if (root.has("faults")) {
    auto f = root["faults"];
    f.check_keys({"drop_status_fraction", "drop_command_fraction", "release_velocity_sigma"});
    auto fraction = [&](const char* key) {
      const double v = f.get(key, 0.0);
      if (!(v >= 0 && v <= 1)) f[key].fail("must be a fraction in [0, 1]");
      return v;
    };
    c.faults.drop_status_fraction = fraction("drop_status_fraction");
    c.faults.drop_command_fraction = fraction("drop_command_fraction");
    c.faults.release_velocity_sigma = f.get("release_velocity_sigma", 0.0);
    if (!(c.faults.release_velocity_sigma >= 0 && c.faults.release_velocity_sigma <= 1))
      f["release_velocity_sigma"].fail("must be a relative std dev in [0, 1] (0.02 = 2 %)");
  }
  if (root.has("cameras")) {
    auto cams = root["cameras"];
    if (!cams.is_sequence() && !cams.yaml().IsNull()) cams.fail("expected a list of cameras");
    for (std::size_t i = 0; i < cams.size(); ++i) c.model.cameras.push_back(load_camera(cams.at(i)));
  }
  finish_sim_config(c);
  return c;
}

void finish_sim_config(SimConfig& c) {
  c.robot = load_robot(c.robot_name, c.profile,
                       c.gripper_profile);  // throws ConfigError naming the robot / profile
  const std::string where = "sim config: ";
  if (c.clock.period_us != 1000 && c.clock.period_us != 2000 && c.clock.period_us != 5000)
    throw ConfigError(where + "clock.period_us: expected 1000, 2000 or 5000, found " +
                      std::to_string(c.clock.period_us));
  if (c.clock.realtime_step_margin_us >= c.clock.period_us)
    throw ConfigError(where + "clock.realtime_step_margin_us: must be below the period (" +
                      std::to_string(c.clock.period_us) + " us), found " +
                      std::to_string(c.clock.realtime_step_margin_us));
  if (c.driver.model == DriverModel::kDrake && c.clock.period_us != app_period_us(c.driver.app))
    throw ConfigError(where + "clock.period_us: the " + app_name(c.driver.app) + " app runs FRI at " +
                      std::to_string(app_period_us(c.driver.app)) + " us, found " +
                      std::to_string(c.clock.period_us));
  const double ratio = c.clock.period_us * 1e-6 / c.model.timestep_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1)
    throw ConfigError(where + "timestep_s: the FRI period must be a whole number of timesteps");
  if (c.model.timestep_s > 0.001) throw ConfigError(where + "timestep_s: must be <= 0.001 s");
  if (c.model.timestep_s < 1e-5)  // 100 substeps per 1 ms period: finer is no more accurate here, only slower
    throw ConfigError(where + "timestep_s: must be >= 1e-5 s");
  for (int i = 0; i < kNumJoints; ++i)
    if (c.initial_q_rad(i) < c.robot.joints[i].lower_rad || c.initial_q_rad(i) > c.robot.joints[i].upper_rad)
      throw ConfigError(where + "initial_q_deg: joint " + std::to_string(i + 1) + " outside its range");
  if (c.model.balls.count < 0 || c.model.balls.count > 20)
    throw ConfigError(where + "balls.count: expected 0..20, found " + std::to_string(c.model.balls.count));
  const auto& f = c.faults;
  for (double v : {f.drop_status_fraction, f.drop_command_fraction, f.release_velocity_sigma})
    if (!(v >= 0 && v <= 1))
      throw ConfigError(where +
                        "faults: drop fractions and release_velocity_sigma must be in [0, 1], found " +
                        std::to_string(v));
  const auto& g = c.robot.gripper;
  if (c.wsg.initial_opening_mm < g.stroke_min_mm || c.wsg.initial_opening_mm > g.stroke_max_mm)
    throw ConfigError(where + "wsg.initial_opening_mm: outside the stroke");
  c.wsg_driver.stroke_mm = g.stroke_max_mm;  // the driver reads the gripper's limits from the gripper
  c.wsg_driver.max_speed_mm_s = g.speed_max_mm_s;
  c.wsg_driver.host_clock_offset_us =
      c.driver.model == DriverModel::kDrake ? c.driver.host_clock_offset_us : 0;
  if (c.wsg_driver.model == WsgDriverModel::kDrake && c.wsg_driver.loop_period_us < c.clock.period_us)
    throw ConfigError(where + "wsg_driver.loop_ms: shorter than the simulator's period (" +
                      std::to_string(c.clock.period_us) + " us): a pass runs at most once per period");
  try {
    make_mjcf(c.robot, c.model);  // validates the model options
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where + e.what());
  }
}

SimConfig load_sim_config_file(const std::string& path) {
  return load_sim_config(ConfigNode::load_file(path.empty() ? config_dir() + "/sim.yaml" : path));
}

}  // namespace juggler::sim
