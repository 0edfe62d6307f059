#include "daemon/common/robot_description.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "daemon/common/config.hpp"

namespace juggler {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d inertia_from(const ConfigNode& n) {
  auto v = n.as_doubles(6);  // ixx iyy izz ixy ixz iyz
  Eigen::Matrix3d I;
  I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const auto& ev = es.eigenvalues();
  if (ev.minCoeff() <= 0) n.fail("inertia is not positive definite");
  if (ev(0) + ev(1) < ev(2) * (1 - 1e-9)) n.fail("inertia violates the triangle inequality");
  return I;
}

// Bounds on any profile's limits: the seed profile's 10 rad/s, 300 Nm, 50 rad/s^2 fit well inside.
constexpr double kMostVelocityRadS = 20, kMostTorqueNm = 1000,
                 kMostAccelerationRadS2 = 20000;  // datasheet: torque-only bounds on the wrist

//! Seven positive limits, each at most `most` (after `scale`): a limit beyond what any arm of the kind can do
//! is a typo or a loosened limit, and fails at start.
JointVector joint_vector(const ConfigNode& n, double scale, double most) {
  auto v = n.as_doubles(kNumJoints);
  JointVector out;
  for (int i = 0; i < kNumJoints; ++i) {
    if (v[i] <= 0) n.at(i).fail("a limit must be positive");
    if (v[i] * scale > most)
      n.at(i).fail("a limit must be at most " + std::to_string(most / scale).substr(0, 6));
    out(i) = v[i] * scale;
  }
  return out;
}

// Names the keys of a profiles map, for an error that lists them.
std::string known_keys(const ConfigNode& map) {
  std::string known;
  for (const auto& kv : map.yaml()) known += (known.empty() ? "" : ", ") + kv.first.as<std::string>();
  return known;
}

FingerMotion load_finger_motion(const ConfigNode& p, const std::string& name, const GripperDescription& d) {
  p.check_keys({"reference", "speed_mm_s", "acceleration_mm_s2", "servo_kp_n_m", "servo_kd_ns_m",
                "drive_force_n", "force_max_n"});
  FingerMotion m;
  m.name = name;
  const std::string ref = p["reference"].as_string();
  if (ref == "trapezoid") {
    m.reference = FingerReference::kTrapezoid;
    m.speed_mm_s = p["speed_mm_s"].as_double();
    m.accel_mm_s2 = p["acceleration_mm_s2"].as_double();
    if (!(m.speed_mm_s >= d.speed_min_mm_s))
      p["speed_mm_s"].fail("must be at least the gripper's least speed");
    if (!(m.accel_mm_s2 > 0)) p["acceleration_mm_s2"].fail("must be positive");
  } else if (ref == "step") {
    m.reference = FingerReference::kStep;
    if (p.has("speed_mm_s") || p.has("acceleration_mm_s2"))
      p.fail("a step reference has no speed or acceleration limit");
  } else {
    p["reference"].fail("expected trapezoid or step, got '" + ref + "'");
  }
  m.kp_n_m = p["servo_kp_n_m"].as_double();
  m.kd_ns_m = p["servo_kd_ns_m"].as_double();
  if (!(m.kp_n_m > 0)) p["servo_kp_n_m"].fail("must be positive");
  if (!(m.kd_ns_m >= 0)) p["servo_kd_ns_m"].fail("must be >= 0");
  m.drive_force_n = p.get("drive_force_n", 0.0);
  if (!(m.drive_force_n >= 0 && m.drive_force_n <= 1000)) p["drive_force_n"].fail("must be in [0, 1000] N");
  m.force_max_n = p.get("force_max_n", d.force_max_n);
  if (!(m.force_max_n >= d.force_min_n && m.force_max_n <= d.force_max_n))
    p["force_max_n"].fail("must lie in the gripper's force range");
  return m;
}

GripperDescription load_gripper(const ConfigNode& g, const std::string& profile) {
  g.check_keys({"name", "body", "finger", "grasp_point", "stroke_mm", "speed_mm_s", "force_n",
                "acceleration_mm_s2", "nominal_opening_mm", "profiles"});
  GripperDescription d;
  auto body = g["body"];
  d.body_mass_kg = body["mass"].as_double();
  d.body_com = body["com"].as_vec3();
  d.body_inertia = inertia_from(body["inertia"]);
  d.body_half_size = body["half_size"].as_vec3();
  auto finger = g["finger"];
  d.finger_mass_kg = finger["mass"].as_double();
  d.finger_half_size = finger["half_size"].as_vec3();
  d.finger_base_z = finger["base_z"].as_double();
  d.grasp_point = g["grasp_point"].as_vec3();
  auto pair = [](const ConfigNode& n, double& lo, double& hi) {
    auto v = n.as_doubles(2);
    if (v[0] > v[1]) n.fail("expected [min, max] with min <= max");
    lo = v[0];
    hi = v[1];
  };
  pair(g["stroke_mm"], d.stroke_min_mm, d.stroke_max_mm);
  pair(g["speed_mm_s"], d.speed_min_mm_s, d.speed_max_mm_s);
  pair(g["force_n"], d.force_min_n, d.force_max_n);
  pair(g["acceleration_mm_s2"], d.accel_min_mm_s2, d.accel_max_mm_s2);
  d.nominal_opening_mm = g["nominal_opening_mm"].as_double();
  auto profiles = g["profiles"];
  if (!profiles.has(profile))
    profiles.fail("unknown gripper profile '" + profile + "' (known: " + known_keys(profiles) + ")");
  d.motion = load_finger_motion(profiles[profile], profile, d);
  return d;
}

}  // namespace

JointVector RobotDescription::lower() const {
  JointVector v;
  for (int i = 0; i < kNumJoints; ++i) v(i) = joints[i].lower_rad;
  return v;
}

JointVector RobotDescription::upper() const {
  JointVector v;
  for (int i = 0; i < kNumJoints; ++i) v(i) = joints[i].upper_rad;
  return v;
}

std::string robot_file(const std::string& name_or_path) {
  if (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml") return name_or_path;
  return config_dir() + "/robots/" + name_or_path + ".yaml";
}

RobotDescription load_robot(const std::string& name_or_path, const std::string& profile,
                            const std::string& gripper_profile) {
  const std::string file = robot_file(name_or_path);
  auto root = ConfigNode::load_file(file);
  root.check_keys(
      {"name", "model", "payload_kg", "joints", "flange", "base_mass", "mount", "profiles", "gripper"});
  RobotDescription r;
  r.source = file;
  r.name = root["name"].as_string();
  r.model = root["model"].as_string();
  r.payload_kg = root["payload_kg"].as_double();
  auto joints = root["joints"];
  if (joints.size() != kNumJoints) joints.fail("expected 7 joints, found " + std::to_string(joints.size()));
  for (int i = 0; i < kNumJoints; ++i) {
    auto j = joints.at(i);
    j.check_keys({"name", "origin", "axis", "range_deg", "mass", "com", "inertia", "radius"});
    auto& d = r.joints[i];
    d.name = j["name"].as_string();
    d.origin = j["origin"].as_vec3();
    d.axis = j["axis"].as_vec3();
    if (std::abs(d.axis.norm() - 1) > 1e-9) j["axis"].fail("axis must be a unit vector");
    auto range = j["range_deg"].as_doubles(2);
    if (range[0] >= range[1]) j["range_deg"].fail("expected [lower, upper] with lower < upper");
    d.lower_rad = range[0] * kDeg;
    d.upper_rad = range[1] * kDeg;
    d.mass_kg = j["mass"].as_double();
    if (d.mass_kg <= 0) j["mass"].fail("mass must be positive");
    d.com = j["com"].as_vec3();
    d.inertia = inertia_from(j["inertia"]);
    d.radius_m = j.get("radius", d.radius_m);
    if (!(d.radius_m > 0 && d.radius_m < 0.3)) j["radius"].fail("must be in (0, 0.3) m");
  }
  r.flange = root["flange"].as_vec3();
  r.base_mass_kg = root["base_mass"].as_double();
  if (root.has("mount")) {
    auto m = root["mount"];
    m.check_keys({"height_m", "pedestal_radius_m"});
    r.mount_height_m = m.get("height_m", r.mount_height_m);
    if (!(r.mount_height_m >= 0 && r.mount_height_m <= 2)) m["height_m"].fail("must be in [0, 2] m");
    r.pedestal_radius_m = m.get("pedestal_radius_m", r.pedestal_radius_m);
    if (!(r.pedestal_radius_m > 0 && r.pedestal_radius_m <= 1))
      m["pedestal_radius_m"].fail("must be in (0, 1] m");
  }

  auto profiles = root["profiles"];
  if (!profiles.has(profile))
    profiles.fail("unknown profile '" + profile + "' (known: " + known_keys(profiles) + ")");
  auto p = profiles[profile];
  p.check_keys({"velocity_deg_s", "velocity_rad_s", "torque_nm", "acceleration_rad_s2"});
  r.profile.name = profile;
  if (p.has("velocity_deg_s"))
    r.profile.velocity_rad_s = joint_vector(p["velocity_deg_s"], kDeg, kMostVelocityRadS);
  else
    r.profile.velocity_rad_s = joint_vector(p["velocity_rad_s"], 1.0, kMostVelocityRadS);
  r.profile.torque_nm = joint_vector(p["torque_nm"], 1.0, kMostTorqueNm);
  r.profile.acceleration_rad_s2 = joint_vector(p["acceleration_rad_s2"], 1.0, kMostAccelerationRadS2);

  auto g = root["gripper"];
  if (g.has("include")) {
    const std::string dir = file.substr(0, file.find_last_of('/') + 1);
    r.gripper = load_gripper(ConfigNode::load_file(dir + g["include"].as_string()), gripper_profile);
  } else {
    r.gripper = load_gripper(g, gripper_profile);
  }
  return r;
}

}  // namespace juggler
