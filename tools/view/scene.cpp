#include "tools/view/scene.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace juggler::view {

namespace {

// The MJCF of the simulator's world, with a light sky for Look::kPeople (the simulator's own text otherwise).
std::string world_mjcf(const RobotDescription& robot, const sim::ModelOptions& options, Look look) {
  std::string xml = sim::make_mjcf(robot, options);
  if (look == Look::kPeople) {
    const std::string sky =
        "  <asset><texture type=\"skybox\" builtin=\"gradient\" rgb1=\"0.97 0.98 1\" rgb2=\"0.78 0.84 0.92\" "
        "width=\"256\" height=\"256\"/></asset>\n";
    xml.insert(xml.find("  <worldbody>"), sky);
  }
  return xml;
}

constexpr double kOutOfSight = -100;  // [m] z of a ball that is not drawn

}  // namespace

SceneModel::SceneModel(const RobotDescription& robot, int max_balls, Look look)
    : max_balls_(max_balls), floor_z_(-robot.mount_height_m) {
  sim::ModelOptions options;
  options.balls.count = max_balls;
  model_ = sim::load_mjcf(world_mjcf(robot, options, look));
  index_ = sim::index_model(model_.get(), max_balls);
  data_.reset(mj_makeData(model_.get()));
  // a brighter headlight than MuJoCo's default: the arm's far side stays readable
  auto& head = model_->vis.headlight;
  for (int i = 0; i < 3; ++i) head.ambient[i] = 0.3f, head.diffuse[i] = 0.6f;
  if (look == Look::kPeople) {  // a light floor under a brighter light
    if (index_.floor_geom >= 0) {
      float* rgba = model_->geom_rgba + 4 * index_.floor_geom;
      rgba[0] = 0.95f, rgba[1] = 0.95f, rgba[2] = 0.93f;
    }
    for (int i = 0; i < model_->nlight; ++i)
      for (int k = 0; k < 3; ++k)
        model_->light_diffuse[3 * i + k] = 0.9f, model_->light_ambient[3 * i + k] = 0.25f;
  }
}

void SceneModel::apply(const ViewState& s) {
  mjData* d = data_.get();
  for (int j = 0; j < kNumJoints; ++j) d->qpos[index_.arm_qpos[static_cast<size_t>(j)]] = s.q[j];
  for (int k = 0; k < 2; ++k) d->qpos[index_.finger_qpos[static_cast<size_t>(k)]] = 0.5e-3 * s.gap_mm;
  std::vector<bool> named(static_cast<size_t>(max_balls_), false);
  for (const auto& b : s.drawn_balls().balls) {
    if (b.id < 0 || b.id >= max_balls_) continue;
    named[static_cast<size_t>(b.id)] = true;
    double* p = d->qpos + index_.ball_qpos[static_cast<size_t>(b.id)];
    p[0] = b.p.x(), p[1] = b.p.y(), p[2] = b.p.z();
    p[3] = 1, p[4] = p[5] = p[6] = 0;
  }
  for (int i = 0; i < max_balls_; ++i)
    if (!named[static_cast<size_t>(i)]) {
      double* p = d->qpos + index_.ball_qpos[static_cast<size_t>(i)];
      p[0] = 0, p[1] = 0, p[2] = kOutOfSight;
      p[3] = 1, p[4] = p[5] = p[6] = 0;
    }
  mj_kinematics(model_.get(), d);
}

int SceneModel::update(mjvScene* scn, mjvCamera* cam, const mjvOption* opt,
                       const std::vector<Primitive>& prims) {
  mjv_updateScene(model_.get(), data_.get(), opt, nullptr, cam, mjCAT_ALL, scn);
  return add_primitives(scn, prims);
}

int add_primitives(mjvScene* scn, const std::vector<Primitive>& prims) {
  int dropped = 0;
  for (const auto& p : prims) {
    if (scn->ngeom >= scn->maxgeom) {
      ++dropped;
      continue;
    }
    mjvGeom* g = scn->geoms + scn->ngeom;
    if (p.shape == Primitive::Shape::kSphere) {
      const mjtNum size[3] = {p.size, p.size, p.size};
      const mjtNum pos[3] = {p.a.x(), p.a.y(), p.a.z()};
      mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, p.rgba.data());
    } else {
      mjv_initGeom(g, mjGEOM_CAPSULE, nullptr, nullptr, nullptr, p.rgba.data());
      mjv_makeConnector(g, mjGEOM_CAPSULE, p.size, p.a.x(), p.a.y(), p.a.z(), p.b.x(), p.b.y(), p.b.z());
    }
    g->category = mjCAT_DECOR;
    g->emission = 0.4f;
    ++scn->ngeom;
  }
  return dropped;
}

void default_camera(mjvCamera* cam) {
  mjv_defaultCamera(cam);
  cam->type = mjCAMERA_FREE;
  cam->lookat[0] = 0.3, cam->lookat[1] = 0.0, cam->lookat[2] = 0.55;
  cam->distance = 2.4;
  cam->azimuth = 150;
  cam->elevation = -15;
}

void fit_camera(mjvCamera* cam, const std::vector<Eigen::Vector3d>& points, double aspect, double fovy_deg,
                double margin) {
  if (points.empty()) return;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  // The camera's axes from its azimuth and elevation (MuJoCo's free camera: forward from the angles).
  const double az = cam->azimuth * M_PI / 180, el = cam->elevation * M_PI / 180;
  const Eigen::Vector3d fwd(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(fwd);
  const double tan_v = std::tan(0.5 * fovy_deg * M_PI / 180) * (1 - 2 * margin);
  const double tan_h = tan_v * aspect;
  double dist = 0.5;
  for (const auto& p : points) {
    const Eigen::Vector3d r = p - c;
    const double x = std::abs(r.dot(right)), y = std::abs(r.dot(up)), z = r.dot(fwd);
    dist = std::max({dist, x / tan_h - z, y / tan_v - z});
  }
  cam->type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam->lookat[i] = c[i];
  cam->distance = dist;
}

mjvGLCamera view_camera(const mjvScene& scn) { return mjv_averageCamera(&scn.camera[0], &scn.camera[1]); }

bool project_to_pixel(const mjvGLCamera& cam, int width, int height, const Eigen::Vector3d& p, double* col,
                      double* row) {
  const Eigen::Vector3d pos(cam.pos[0], cam.pos[1], cam.pos[2]);
  const Eigen::Vector3d fwd(cam.forward[0], cam.forward[1], cam.forward[2]);
  const Eigen::Vector3d up(cam.up[0], cam.up[1], cam.up[2]);
  const Eigen::Vector3d right = fwd.cross(up);
  const Eigen::Vector3d r = p - pos;
  const double z = r.dot(fwd);
  if (z <= 0) return false;
  // mjr_render's frustum: [center -+ half width] x [bottom, top] at the near plane, half width from the
  // aspect
  const double aspect = static_cast<double>(width) / height;
  const double half_w = 0.5 * aspect * (cam.frustum_top - cam.frustum_bottom);
  const double xn = cam.frustum_near * r.dot(right) / z, yn = cam.frustum_near * r.dot(up) / z;
  *col = (xn - (cam.frustum_center - half_w)) / (2 * half_w) * width;
  *row = height - (yn - cam.frustum_bottom) / (cam.frustum_top - cam.frustum_bottom) * height;
  return true;
}

Renderer::Renderer(const mjModel* m, bool offscreen)
    : scene_(std::make_unique<mjvScene>()), context_(std::make_unique<mjrContext>()) {
  mjv_defaultScene(scene_.get());
  mjr_defaultContext(context_.get());
  mjv_defaultOption(&option_);
  mjv_makeScene(m, scene_.get(), 6000);
  mjr_makeContext(m, context_.get(), mjFONTSCALE_100);
  if (offscreen) {
    mjr_setBuffer(mjFB_OFFSCREEN, context_.get());
    if (context_->currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("MuJoCo: no offscreen buffer");
  }
}

Renderer::~Renderer() {
  mjr_freeContext(context_.get());
  mjv_freeScene(scene_.get());
}

namespace {

// One joint's row of margin bars: position, velocity, torque, each filled by its margin, coloured from red
// (at the limit) to green.
void margin_row(const mjrRect& row, const JointMargins& m) {
  const double values[3] = {m.position, m.velocity, m.torque};
  const int w = row.width / 3;
  for (int k = 0; k < 3; ++k) {
    const mjrRect slot{row.left + k * w + 2, row.bottom + 2, w - 4, row.height - 4};
    mjr_rectangle(slot, 0.15f, 0.15f, 0.15f, 0.85f);
    const double v = std::clamp(values[k], 0.0, 1.0);
    const float red = static_cast<float>(std::min(1.0, 2 * (1 - v))),
                green = static_cast<float>(std::min(1.0, 2 * v));
    mjrRect fill = slot;
    fill.width = std::max(1, static_cast<int>(std::lround(v * slot.width)));
    mjr_rectangle(fill, red, green, 0.1f, 0.95f);
  }
}

}  // namespace

void Renderer::draw(const mjrRect& viewport, SceneModel& scene, mjvCamera& cam,
                    const std::vector<Primitive>& prims, const Hud& hud) {
  scene.update(scene_.get(), &cam, &option_, prims);
  scene_->flags[mjRND_SHADOW] = 1;
  mjr_render(viewport, scene_.get(), context_.get());
  if (!hud.help_keys.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, hud.help_keys.c_str(), hud.help_what.c_str(),
                context_.get());
  if (!hud.status_keys.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, hud.status_keys.c_str(),
                hud.status_values.c_str(), context_.get());
  if (hud.show_margins) {
    const int row_h = 20, width = 240, label_w = 34;
    const int top = viewport.bottom + 8 + (kNumJoints + 1) * row_h;  // bottom right
    const int left = viewport.left + viewport.width - width - 8;
    const mjrRect header{left, top - row_h, width, row_h};
    mjr_rectangle({left - 4, top - (kNumJoints + 1) * row_h - 4, width + 8, (kNumJoints + 1) * row_h + 8}, 0,
                  0, 0, 0.45f);
    const int w = (width - label_w) / 3;
    const char* titles[3] = {"q", "qd", "tau"};
    for (int k = 0; k < 3; ++k)
      mjr_label({left + label_w + k * w, header.bottom, w, row_h}, mjFONT_NORMAL, titles[k], 0, 0, 0, 0, 1, 1,
                1, context_.get());
    for (int j = 0; j < kNumJoints; ++j) {
      const int bottom = top - (j + 2) * row_h;
      const std::string name = "J" + std::to_string(j + 1);
      mjr_label({left, bottom, label_w, row_h}, mjFONT_NORMAL, name.c_str(), 0, 0, 0, 0, 1, 1, 1,
                context_.get());
      margin_row({left + label_w, bottom, width - label_w, row_h}, hud.margins[static_cast<size_t>(j)]);
    }
  }
}

void Renderer::draw_image(const cv::Mat& bgr, const mjrRect& where) {
  if (bgr.empty() || where.width <= 0 || where.height <= 0) return;
  const double s =
      std::min(static_cast<double>(where.width) / bgr.cols, static_cast<double>(where.height) / bgr.rows);
  const int w = std::max(1, static_cast<int>(bgr.cols * s)), h = std::max(1, static_cast<int>(bgr.rows * s));
  cv::Mat scaled, rgb;
  cv::resize(bgr, scaled, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::cvtColor(scaled, rgb, cv::COLOR_BGR2RGB);
  cv::flip(rgb, rgb, 0);  // GL's first row is the bottom
  const mjrRect at{where.left + (where.width - w) / 2, where.bottom + (where.height - h) / 2, w, h};
  mjr_drawPixels(rgb.data, nullptr, at, context_.get());
}

cv::Mat Renderer::read(const mjrRect& viewport) {
  cv::Mat rgb(viewport.height, viewport.width, CV_8UC3);
  mjr_readPixels(rgb.data, nullptr, viewport, context_.get());
  cv::Mat bgr;
  cv::flip(rgb, bgr, 0);
  cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace juggler::view
