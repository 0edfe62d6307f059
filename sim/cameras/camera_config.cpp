#include "sim/cameras/camera_config.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

namespace juggler::sim {

std::vector<CameraConfig> default_cameras() {
  const Eigen::Vector3d centre(0.4, 0.0, 1.1);  // [m] where the balls fly
  const double radius_m = 1.6, height_m = 1.3;
  std::vector<CameraConfig> cams;
  const char* names[3] = {"front", "left", "right"};
  for (int i = 0; i < 3; ++i) {
    const double az = i * 2.0 * M_PI / 3.0;
    CameraConfig c;
    c.name = names[i];
    c.pos =
        Eigen::Vector3d(centre.x() + radius_m * std::cos(az), centre.y() + radius_m * std::sin(az), height_m);
    c.lookat = centre;
    cams.push_back(c);
  }
  return cams;
}

namespace {

std::vector<std::string> strings(const ConfigNode& n) {
  std::vector<std::string> out;
  if (!n.is_sequence()) n.fail("expected a list of strings");
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(n.at(i).as_string());
  return out;
}

CameraConfig load_camera(const ConfigNode& n) {
  n.check_keys({"name", "pos", "lookat", "fovy_deg", "width", "height"});
  CameraConfig c;
  c.name = n["name"].as_string();
  if (c.name.empty()) n["name"].fail("must not be empty");
  c.pos = n["pos"].as_vec3();
  c.lookat = n["lookat"].as_vec3();
  c.fovy_deg = n.get("fovy_deg", c.fovy_deg);
  c.width = n.get("width", c.width);
  c.height = n.get("height", c.height);
  if (!(c.fovy_deg > 1 && c.fovy_deg < 170)) n["fovy_deg"].fail("must be in (1, 170) degrees");
  if (c.width < 8 || c.width > 4096) n["width"].fail("must be in [8, 4096] px");
  if (c.height < 8 || c.height > 4096) n["height"].fail("must be in [8, 4096] px");
  if ((c.lookat - c.pos).norm() < 1e-6) n["lookat"].fail("must differ from pos");
  return c;
}

}  // namespace

CameraRigConfig load_camera_rig_config(const ConfigNode& n) {
  n.check_keys({"enabled", "rate_hz", "depth_format", "rgb", "max_depth_m", "noise", "ball_geom_prefixes",
                "robot_body_prefixes", "list"});
  CameraRigConfig c;
  c.enabled = n.get("enabled", c.enabled);
  c.rate_hz = n.get("rate_hz", c.rate_hz);
  if (!(c.rate_hz > 0 && c.rate_hz <= 1000)) n["rate_hz"].fail("must be in (0, 1000] Hz");
  const std::string fmt = n.get("depth_format", "uint16_mm");
  if (fmt == "uint16_mm")
    c.depth_format = DepthFormat::kUint16Mm;
  else if (fmt == "float32_m")
    c.depth_format = DepthFormat::kFloat32M;
  else
    n["depth_format"].fail("expected uint16_mm or float32_m, got '" + fmt + "'");
  c.rgb = n.get("rgb", c.rgb);
  c.max_depth_m = n.get("max_depth_m", c.max_depth_m);
  if (!(c.max_depth_m > 0)) n["max_depth_m"].fail("must be > 0");
  if (n.has("noise")) {
    const ConfigNode z = n["noise"];
    z.check_keys({"enabled", "sigma_coeff_per_m", "grazing_cos_min", "edge_jump_m", "edge_drop_prob",
                  "dropout_prob", "seed"});
    auto& d = c.noise;
    d.enabled = z.get("enabled", d.enabled);
    d.sigma_coeff_per_m = z.get("sigma_coeff_per_m", d.sigma_coeff_per_m);
    d.grazing_cos_min = z.get("grazing_cos_min", d.grazing_cos_min);
    d.edge_jump_m = z.get("edge_jump_m", d.edge_jump_m);
    d.edge_drop_prob = z.get("edge_drop_prob", d.edge_drop_prob);
    d.dropout_prob = z.get("dropout_prob", d.dropout_prob);
    d.seed = static_cast<std::uint64_t>(z.get("seed", static_cast<int>(d.seed)));
    if (d.sigma_coeff_per_m < 0) z["sigma_coeff_per_m"].fail("must be >= 0");
    for (const char* k : {"grazing_cos_min", "edge_drop_prob", "dropout_prob"}) {
      const double v = z.get(k, 0.0);
      if (v < 0 || v > 1) z[k].fail("must be in [0, 1]");
    }
  }
  if (n.has("ball_geom_prefixes")) c.ball_geom_prefixes = strings(n["ball_geom_prefixes"]);
  if (n.has("robot_body_prefixes")) c.robot_body_prefixes = strings(n["robot_body_prefixes"]);
  if (n.has("list")) {
    const ConfigNode l = n["list"];
    if (!l.is_sequence() || l.size() == 0) l.fail("expected a non-empty list of cameras");
    for (std::size_t i = 0; i < l.size(); ++i) c.cameras.push_back(load_camera(l.at(i)));
  } else {
    c.cameras = default_cameras();
  }
  return c;
}

CameraRigConfig load_camera_rig_config_file(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  if (!root.has("cameras")) {
    CameraRigConfig c;
    c.cameras = default_cameras();
    return c;
  }
  return load_camera_rig_config(root["cameras"]);
}

std::string camera_xyaxes(const Eigen::Vector3d& pos, const Eigen::Vector3d& lookat) {
  const Eigen::Vector3d fwd = (lookat - pos).normalized();  // MuJoCo cameras look along their -z
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(fwd.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d x = fwd.cross(up).normalized();
  const Eigen::Vector3d y = x.cross(fwd).normalized();
  std::ostringstream s;
  s.precision(9);
  s << x.x() << ' ' << x.y() << ' ' << x.z() << ' ' << y.x() << ' ' << y.y() << ' ' << y.z();
  return s.str();
}

std::string camera_mjcf(const CameraConfig& cam) {
  std::ostringstream s;
  s.precision(9);
  s << "<camera name=\"" << cam.name << "\" pos=\"" << cam.pos.x() << ' ' << cam.pos.y() << ' ' << cam.pos.z()
    << "\" xyaxes=\"" << camera_xyaxes(cam.pos, cam.lookat) << "\" fovy=\"" << cam.fovy_deg << "\"/>";
  return s.str();
}

}  // namespace juggler::sim
