#include "sim/model/sim_model.hpp"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace juggler::sim {
namespace {

std::string v3(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(17) << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}

std::string num(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

std::string full_inertia(const Eigen::Matrix3d& I) {
  std::ostringstream s;
  s << std::setprecision(17) << I(0, 0) << ' ' << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' '
    << I(0, 2) << ' ' << I(1, 2);
  return s.str();
}

// xyaxes of a camera at `pos` looking at `lookat` with the world's z up (MuJoCo cameras look along -z).
std::string camera_axes(const CameraSpec& c) {
  Eigen::Vector3d f = (c.lookat - c.pos).normalized();
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  Eigen::Vector3d x = f.cross(up).normalized();
  Eigen::Vector3d y = x.cross(f).normalized();
  return v3(x) + ' ' + v3(y);
}

void check_options(const ModelOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("sim model: " + what); };
  if (!(o.timestep_s > 0 && o.timestep_s <= 0.001)) bad("timestep_s must be in (0, 0.001] s");
  if (!(o.contact_timeconst_s >= 2 * o.timestep_s)) bad("contact_timeconst_s must be >= 2 timesteps");
  if (o.balls.count < 0 || o.balls.count > 20) bad("balls.count must be 0..20");
  if (!(o.balls.radius_m > 0 && o.balls.radius_m < 0.2)) bad("balls.radius_m must be in (0, 0.2) m");
  if (!(o.balls.mass_kg > 0 && o.balls.mass_kg < 5)) bad("balls.mass_kg must be in (0, 5) kg");
  if (!(o.balls.restitution > 0 && o.balls.restitution <= 1)) bad("balls.restitution must be in (0, 1]");
  if (!(o.balls.friction >= 0 && o.balls.friction <= 3)) bad("balls.friction must be in [0, 3]");
  for (const auto& c : o.cameras) {
    if (c.name.empty()) bad("camera without a name");
    if (c.width <= 0 || c.height <= 0 || c.width > 4096 || c.height > 4096)
      bad("camera " + c.name + ": bad size");
    if (!(c.fovy_deg > 1 && c.fovy_deg < 179)) bad("camera " + c.name + ": fovy_deg must be in (1, 179)");
    if ((c.lookat - c.pos).norm() < 1e-6) bad("camera " + c.name + ": lookat equals pos");
  }
}

void gripper_xml(std::ostringstream& x, const RobotDescription& robot, const std::string& ind) {
  const auto& g = robot.gripper;
  const double max_half = 0.5e-3 * g.stroke_max_mm;
  x << ind << "<body name=\"wsg_body\" pos=\"" << v3(robot.flange) << "\">\n";
  x << ind << "  <inertial pos=\"" << v3(g.body_com) << "\" mass=\"" << num(g.body_mass_kg)
    << "\" fullinertia=\"" << full_inertia(g.body_inertia) << "\"/>\n";
  x << ind << "  <geom name=\"wsg_palm\" class=\"robot\" type=\"box\" size=\"" << v3(g.body_half_size)
    << "\" pos=\"0 0 " << num(g.body_half_size.z()) << "\" rgba=\"0.3 0.3 0.35 1\"/>\n";
  x << ind << "  <site name=\"grasp_point\" pos=\"" << v3(g.grasp_point) << "\" size=\"0.005\"/>\n";
  const double a = 2 * g.finger_half_size.x(), b = 2 * g.finger_half_size.y(), c = 2 * g.finger_half_size.z();
  const double m = g.finger_mass_kg;
  const Eigen::Vector3d I(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12);
  const char* names[2] = {"left", "right"};
  for (int k = 0; k < 2; ++k) {
    const double side = k == 0 ? -1.0 : 1.0;  // left finger at -x, right at +x
    const Eigen::Vector3d centre(side * g.finger_half_size.x(), 0, 0);
    x << ind << "  <body name=\"wsg_finger_" << names[k] << "\" pos=\"0 0 "
      << num(g.finger_base_z + g.finger_half_size.z()) << "\">\n";
    x << ind << "    <joint name=\"wsg_finger_" << names[k] << "_slide\" type=\"slide\" axis=\"" << side
      << " 0 0\" limited=\"true\" range=\"0 " << num(max_half) << "\"/>\n";
    x << ind << "    <inertial pos=\"" << v3(centre) << "\" mass=\"" << num(m) << "\" diaginertia=\"" << v3(I)
      << "\"/>\n";
    x << ind << "    <geom name=\"wsg_finger_" << names[k] << "\" class=\"robot\" type=\"box\" pos=\""
      << v3(centre) << "\" size=\"" << v3(g.finger_half_size) << "\" rgba=\"0.6 0.6 0.65 1\"/>\n";
    x << ind << "  </body>\n";
  }
  x << ind << "</body>\n";
}

}  // namespace

double damping_ratio_for_restitution(double e) {
  const double l = std::log(e);
  return std::max(0.01, -l / std::sqrt(M_PI * M_PI + l * l));
}

std::string make_mjcf(const RobotDescription& robot, const ModelOptions& o) {
  check_options(o);
  int offw = o.cameras.empty() ? 640 : 1,
      offh = o.cameras.empty() ? 480 : 1;  // MuJoCo's default without cameras
  for (const auto& c : o.cameras) {
    offw = std::max(offw, c.width);
    offh = std::max(offh, c.height);
  }
  std::ostringstream x;
  // Soft contacts with little damping gain energy at short time constants (measured: tc = 2 ms, zeta 0.2
  // at dt = 1 ms bounces back 3x faster); keep tc * zeta >= 0.8 dt, which held restitution within 10 %.
  const double zeta = damping_ratio_for_restitution(o.balls.restitution);
  const double tc = std::max(o.contact_timeconst_s, 0.8 * o.timestep_s / zeta);
  const std::string solref = num(tc) + " " + num(zeta);
  x << "<mujoco model=\"juggler_" << robot.name << "\">\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n";
  x << "  <option timestep=\"" << num(o.timestep_s) << "\" gravity=\"0 0 -9.81\" integrator=\"Euler\"/>\n";
  x << "  <size njmax=\"600\" nconmax=\"150\"/>\n";
  x << "  <visual><global offwidth=\"" << offw << "\" offheight=\"" << offh << "\"/>"
    << "<map znear=\"0.01\" zfar=\"50\"/></visual>\n";
  // Contact filtering: balls (contype 1) touch everything; the robot and the floor (contype 0) only balls.
  // Friction mixes by maximum, so the robot and floor carry none of their own: the ball's value applies.
  x << "  <default>\n";
  x << "    <geom solref=\"" << solref << "\" friction=\"0 0 0\" contype=\"0\" conaffinity=\"1\"/>\n";
  x << "    <joint armature=\"" << num(o.arm_armature) << "\" damping=\"" << num(o.arm_damping) << "\"/>\n";
  x << "    <default class=\"robot\"><geom contype=\"0\" conaffinity=\"1\"/></default>\n";
  x << "    <default class=\"ball\"><geom type=\"sphere\" contype=\"1\" conaffinity=\"1\" friction=\""
    << num(o.balls.friction) << " 0.005 0.0001\" rgba=\"0.95 0.8 0.1 1\"/></default>\n";
  x << "  </default>\n";
  x << "  <worldbody>\n";
  x << "    <light pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>\n";
  // the floor lies mount_height_m below the base, which stands on a pedestal (balls bounce off both)
  const double floor_z = -robot.mount_height_m;
  if (o.floor)
    x << "    <geom name=\"floor\" type=\"plane\" pos=\"0 0 " << num(floor_z)
      << "\" size=\"5 5 0.1\" rgba=\"0.5 0.55 0.5 1\"/>\n";
  if (robot.mount_height_m > 0)
    x << "    <geom name=\"pedestal\" class=\"robot\" type=\"cylinder\" fromto=\"0 0 " << num(floor_z)
      << " 0 0 0\" size=\"" << num(robot.pedestal_radius_m) << "\" rgba=\"0.35 0.35 0.38 1\"/>\n";
  for (const auto& c : o.cameras)
    x << "    <camera name=\"" << c.name << "\" pos=\"" << v3(c.pos) << "\" xyaxes=\"" << camera_axes(c)
      << "\" fovy=\"" << num(c.fovy_deg) << "\"/>\n";
  std::string ind = "    ";
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& j = robot.joints[i];
    x << ind << "<body name=\"iiwa_link_" << i + 1 << "\" pos=\"" << v3(j.origin) << "\">\n";
    x << ind << "  <joint name=\"" << j.name << "\" type=\"hinge\" axis=\"" << v3(j.axis)
      << "\" limited=\"true\" range=\"" << num(j.lower_rad) << ' ' << num(j.upper_rad) << "\"/>\n";
    x << ind << "  <inertial pos=\"" << v3(j.com) << "\" mass=\"" << num(j.mass_kg) << "\" fullinertia=\""
      << full_inertia(j.inertia) << "\"/>\n";
    const Eigen::Vector3d tip = i + 1 < kNumJoints ? robot.joints[i + 1].origin : robot.flange;
    x << ind << "  <geom name=\"iiwa_link_" << i + 1
      << "_capsule\" class=\"robot\" type=\"capsule\" fromto=\"0 0 0 " << v3(tip) << "\" size=\""
      << num(j.radius_m) << "\" rgba=\"0.9 0.45 0.1 1\"/>\n";
    if (i + 1 == kNumJoints) gripper_xml(x, robot, ind + "  ");
    ind += "  ";
  }
  for (int i = kNumJoints - 1; i >= 0; --i) {
    ind.resize(ind.size() - 2);
    x << ind << "</body>\n";
  }
  const double r = o.balls.radius_m, mb = o.balls.mass_kg, Ib = 0.4 * mb * r * r;
  for (int i = 0; i < o.balls.count; ++i) {
    // Parked on the floor, out of the way, until launched.
    x << "    <body name=\"ball_" << i << "\" pos=\"-1.0 " << num(-0.5 + 0.1 * i) << ' ' << num(floor_z + r)
      << "\">\n";
    x << "      <freejoint name=\"ball_" << i << "_free\"/>\n";
    x << "      <inertial pos=\"0 0 0\" mass=\"" << num(mb) << "\" diaginertia=\"" << num(Ib) << ' '
      << num(Ib) << ' ' << num(Ib) << "\"/>\n";
    x << "      <geom name=\"ball_" << i << "\" class=\"ball\" size=\"" << num(r) << "\"/>\n";
    x << "    </body>\n";
  }
  x << "  </worldbody>\n";
  // The WSG's fingers are driven by one motor through a belt: they move symmetrically.
  x << "  <equality><joint name=\"wsg_coupling\" joint1=\"wsg_finger_left_slide\" "
       "joint2=\"wsg_finger_right_slide\" "
       "polycoef=\"0 1 0 0 0\" solref=\""
    << num(std::max(0.002, 4 * o.timestep_s)) << " 1\"/></equality>\n";
  x << "</mujoco>\n";
  return x.str();
}

ModelPtr load_mjcf(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // large struct: keep it off the stack
  mj_defaultVFS(vfs.get());
  const char* name = "juggler.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("sim model: cannot create the VFS file");
  const int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("sim model: MuJoCo rejected the MJCF: ") + error);
  return ModelPtr(m);
}

ModelPtr build_model(const RobotDescription& robot, const ModelOptions& options) {
  return load_mjcf(make_mjcf(robot, options));
}

ModelIndex index_model(const mjModel* m, int num_balls, const std::vector<CameraSpec>& cameras) {
  auto id = [m](mjtObj type, const std::string& name) {
    const int i = mj_name2id(m, type, name.c_str());
    if (i < 0)
      throw std::runtime_error("sim model: no " + std::string(mju_type2Str(type)) + " named " + name);
    return i;
  };
  ModelIndex ix;
  for (int i = 0; i < kNumJoints; ++i) {
    const int j = m->body_jntadr[id(mjOBJ_BODY, "iiwa_link_" + std::to_string(i + 1))];
    ix.arm_qpos[i] = m->jnt_qposadr[j];
    ix.arm_dof[i] = m->jnt_dofadr[j];
    ix.arm_body[i] = id(mjOBJ_BODY, "iiwa_link_" + std::to_string(i + 1));
    ix.arm_geoms.push_back(id(mjOBJ_GEOM, "iiwa_link_" + std::to_string(i + 1) + "_capsule"));
  }
  ix.arm_body[kNumJoints] = id(mjOBJ_BODY, "wsg_body");
  const char* names[2] = {"left", "right"};
  for (int k = 0; k < 2; ++k) {
    const int j = id(mjOBJ_JOINT, std::string("wsg_finger_") + names[k] + "_slide");
    ix.finger_qpos[k] = m->jnt_qposadr[j];
    ix.finger_dof[k] = m->jnt_dofadr[j];
    ix.finger_geom[k] = id(mjOBJ_GEOM, std::string("wsg_finger_") + names[k]);
  }
  ix.palm_geom = id(mjOBJ_GEOM, "wsg_palm");
  ix.floor_geom = mj_name2id(m, mjOBJ_GEOM, "floor");
  ix.grasp_site = id(mjOBJ_SITE, "grasp_point");
  for (int i = 0; i < num_balls; ++i) {
    const std::string n = "ball_" + std::to_string(i);
    const int b = id(mjOBJ_BODY, n);
    ix.ball_body.push_back(b);
    ix.ball_qpos.push_back(m->jnt_qposadr[m->body_jntadr[b]]);
    ix.ball_dof.push_back(m->jnt_dofadr[m->body_jntadr[b]]);
    ix.ball_geom.push_back(id(mjOBJ_GEOM, n));
  }
  for (const auto& c : cameras) ix.cameras.push_back(id(mjOBJ_CAMERA, c.name));
  return ix;
}

}  // namespace juggler::sim
