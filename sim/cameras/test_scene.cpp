#include "sim/cameras/test_scene.hpp"

#include <algorithm>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace juggler::sim {

std::string test_scene_xml(const std::vector<CameraConfig>& cameras, const TestSceneOptions& opt) {
  std::ostringstream s;
  s << "<mujoco model=\"camera_test\">\n"
    << "  <statistic extent=\"2\" center=\"0.4 0 1\"/>\n"
    << "  <visual><global offwidth=\"" << opt.offwidth << "\" offheight=\"" << opt.offheight << "\"/>"
    << "<map znear=\"0.01\" zfar=\"50\"/><quality shadowsize=\"0\"/></visual>\n"
    << "  <option timestep=\"0.001\"/>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"0 0 4\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" rgba=\"0.6 0.6 0.6 1\"/>\n";
  for (const auto& c : cameras) s << "    " << camera_mjcf(c) << "\n";
  for (int i = 0; i < opt.num_balls; ++i)
    s << "    <body name=\"ball" << i << "\" pos=\"" << 0.2 * i << " 0 1\"><freejoint/>"
      << "<geom name=\"ball" << i << "_geom\" type=\"sphere\" size=\"" << opt.ball_radius_m
      << "\" mass=\"0.024\" rgba=\"1 0.45 0 1\"/></body>\n";
  if (opt.gripper_box)
    s << "    <body name=\"gripper\" mocap=\"true\" pos=\"0 0 0.8\"><geom name=\"gripper_box\" type=\"box\" "
         "size=\""
      << opt.gripper_half_size_m.x() << ' ' << opt.gripper_half_size_m.y() << ' '
      << opt.gripper_half_size_m.z()
      << "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.3 0.3 0.35 1\"/></body>\n";
  s << "  </worldbody>\n</mujoco>\n";
  return s.str();
}

mjModel* load_model_from_string(const std::string& xml) {
  auto vfs_owner = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
  mjVFS& vfs = *vfs_owner;
  mj_defaultVFS(&vfs);
  const char* fname = "scene.xml";
  if (mj_makeEmptyFileVFS(&vfs, fname, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot create scene.xml");
  const int idx = mj_findFileVFS(&vfs, fname);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs.filedata[idx]));
  char err[1000] = "";
  mjModel* m = mj_loadXML(fname, &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("MuJoCo could not load the scene: ") + err);
  return m;
}

void set_ball_state(const mjModel* m, mjData* d, int i, const Eigen::Vector3d& pos_m,
                    const Eigen::Vector3d& vel_mps) {
  const std::string name = "ball" + std::to_string(i);
  const int body = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (body < 0) throw std::runtime_error("no body " + name);
  const int jnt = m->body_jntadr[body];
  const int qa = m->jnt_qposadr[jnt], va = m->jnt_dofadr[jnt];
  for (int k = 0; k < 3; ++k) {
    d->qpos[qa + k] = pos_m[k];
    d->qvel[va + k] = vel_mps[k];
  }
  d->qpos[qa + 3] = 1;
  d->qpos[qa + 4] = d->qpos[qa + 5] = d->qpos[qa + 6] = 0;
}

void set_gripper_pos(const mjModel* m, mjData* d, const Eigen::Vector3d& pos_m) {
  const int body = mj_name2id(m, mjOBJ_BODY, "gripper");
  if (body < 0 || m->body_mocapid[body] < 0) throw std::runtime_error("no mocap body 'gripper'");
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * m->body_mocapid[body] + k] = pos_m[k];
}

}  // namespace juggler::sim
