#include "daemon/perception/camera_model.hpp"

#include <cmath>

namespace juggler::perception {

CameraModel camera_from_lookat(const std::string& name, const Eigen::Vector3d& pos,
                               const Eigen::Vector3d& lookat, double fovy_deg, int width, int height) {
  CameraModel c;
  c.name = name;
  c.width = width;
  c.height = height;
  c.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  c.fx = c.fy;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  const Eigen::Vector3d z = (lookat - pos).normalized();
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(z.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);  // image rows go down
  c.world_from_camera.linear().col(0) = x;
  c.world_from_camera.linear().col(1) = y;
  c.world_from_camera.linear().col(2) = z;
  c.world_from_camera.translation() = pos;
  return c;
}

std::vector<CameraModel> load_camera_models(const ConfigNode& cameras) {
  const ConfigNode list = cameras["list"];
  if (!list.is_sequence() || list.size() == 0) list.fail("expected a non-empty list of cameras");
  std::vector<CameraModel> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode n = list.at(i);
    const std::string name = n["name"].as_string();
    const double fovy = n.get("fovy_deg", 58.0);
    const int w = n.get("width", 320), h = n.get("height", 240);
    if (!(fovy > 1 && fovy < 170)) n["fovy_deg"].fail("must be in (1, 170) degrees");
    if (w < 8 || h < 8) n.fail("width and height must be >= 8 px");
    const Eigen::Vector3d pos = n["pos"].as_vec3(), lookat = n["lookat"].as_vec3();
    if ((lookat - pos).norm() < 1e-6) n["lookat"].fail("must differ from pos");
    for (const auto& c : out)
      if (c.name == name) n["name"].fail("duplicate camera name '" + name + "'");
    out.push_back(camera_from_lookat(name, pos, lookat, fovy, w, h));
  }
  return out;
}

}  // namespace juggler::perception
