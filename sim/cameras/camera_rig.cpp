#include "sim/cameras/camera_rig.hpp"

#include <GL/osmesa.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace juggler::sim {

struct CameraRig::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's default framebuffer (MuJoCo draws into its own FBO)
  int buf_w = 0, buf_h = 0;
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  void make_current() {
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, buf_w, buf_h))
      throw std::runtime_error("CameraRig: OSMesaMakeCurrent failed");
  }
};

Intrinsics intrinsics_from_fovy(double fovy_deg, int width, int height) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

namespace {

bool starts_with_any(const char* name, const std::vector<std::string>& prefixes) {
  if (!name) return false;
  const std::string s(name);
  for (const auto& p : prefixes)
    if (!p.empty() && s.compare(0, p.size(), p) == 0) return true;
  return false;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CameraRig::CameraRig(const mjModel* m, CameraRigConfig config)
    : m_(m), config_(std::move(config)), gl_(std::make_unique<Gl>()), rng_(config_.noise.seed) {
  if (!m_) throw std::runtime_error("CameraRig: null model");
  for (const auto& c : config_.cameras) {
    const int id = mj_name2id(m_, mjOBJ_CAMERA, c.name.c_str());
    if (id < 0) throw std::runtime_error("CameraRig: the model has no camera named '" + c.name + "'");
    if (c.width > m_->vis.global.offwidth || c.height > m_->vis.global.offheight)
      throw std::runtime_error("CameraRig: camera '" + c.name + "' is " + std::to_string(c.width) + "x" +
                               std::to_string(c.height) + " but the model's offscreen buffer is " +
                               std::to_string(m_->vis.global.offwidth) + "x" +
                               std::to_string(m_->vis.global.offheight) +
                               " (<visual><global offwidth offheight>)");
    cam_ids_.push_back(id);
  }
  geom_label_.assign(m_->ngeom, kLabelBackground);
  for (int g = 0; g < m_->ngeom; ++g) {
    const int body = m_->geom_bodyid[g];
    if (starts_with_any(mj_id2name(m_, mjOBJ_GEOM, g), config_.ball_geom_prefixes) ||
        starts_with_any(mj_id2name(m_, mjOBJ_BODY, body), config_.ball_geom_prefixes)) {
      geom_label_[g] = kLabelBall;
      continue;
    }
    for (int b = body; b > 0; b = m_->body_parentid[b])
      if (starts_with_any(mj_id2name(m_, mjOBJ_BODY, b), config_.robot_body_prefixes) ||
          starts_with_any(mj_id2name(m_, mjOBJ_GEOM, g), config_.robot_body_prefixes)) {
        geom_label_[g] = kLabelRobot;
        break;
      }
  }
  gl_->buf_w = m_->vis.global.offwidth;
  gl_->buf_h = m_->vis.global.offheight;
  gl_->buffer.assign(static_cast<std::size_t>(gl_->buf_w) * gl_->buf_h * 4, 0);
  gl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!gl_->ctx) throw std::runtime_error("CameraRig: OSMesaCreateContextExt failed");
  gl_->make_current();
  mjv_defaultScene(&gl_->scn);
  mjv_defaultOption(&gl_->opt);
  mjr_defaultContext(&gl_->con);
  mjv_makeScene(m_, &gl_->scn, 2000);
  mjr_makeContext(m_, &gl_->con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &gl_->con);
  if (gl_->con.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("CameraRig: no offscreen buffer");
  gl_->scn.flags[mjRND_SHADOW] = 0;
  gl_->scn.flags[mjRND_REFLECTION] = 0;
  gl_->scn.flags[mjRND_SKYBOX] = 0;
  int max_px = 0;
  for (const auto& c : config_.cameras) max_px = std::max(max_px, c.width * c.height);
  rgb_buf_.resize(static_cast<std::size_t>(max_px) * 3);
  depth_buf_.resize(max_px);
  depth_lin_.resize(max_px);
}

CameraRig::~CameraRig() {
  if (gl_ && gl_->ctx) {
    OSMesaMakeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, gl_->buf_w, gl_->buf_h);
    mjr_freeContext(&gl_->con);
    mjv_freeScene(&gl_->scn);
    OSMesaDestroyContext(gl_->ctx);
  }
}

bool CameraRig::due(std::int64_t utime) {
  if (utime < next_frame_utime_) return false;
  const double period_us = 1e6 / config_.rate_hz;
  while (next_frame_utime_ <= utime) next_frame_utime_ = std::llround(++frame_count_ * period_us);
  return true;
}

Intrinsics CameraRig::intrinsics(int i) const {
  const auto& c = config_.cameras.at(i);
  return intrinsics_from_fovy(m_->cam_fovy[cam_ids_.at(i)], c.width, c.height);
}

Eigen::Isometry3d CameraRig::world_from_camera(const mjData* d, int i) const {
  const int id = cam_ids_.at(i);
  Eigen::Matrix3d r_mj;  // columns: camera x (right), y (up), z (backwards), world frame
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r_mj(a, b) = d->cam_xmat[9 * id + 3 * a + b];
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r_mj * Eigen::Vector3d(1, -1, -1).asDiagonal();
  t.translation() = Eigen::Vector3d(d->cam_xpos[3 * id], d->cam_xpos[3 * id + 1], d->cam_xpos[3 * id + 2]);
  return t;
}

void CameraRig::render(mjData* d, std::int64_t utime, std::vector<CameraImages>& out) {
  timing_ = RenderTiming{};
  gl_->make_current();
  out.resize(cam_ids_.size());
  for (int i = 0; i < num_cameras(); ++i) {
    out[i].utime = utime;
    render_camera(d, i, out[i]);
  }
}

void CameraRig::render_camera(mjData* d, int i, CameraImages& img) {
  const auto& c = config_.cameras[i];
  const int w = c.width, h = c.height, n = w * h;
  img.name = c.name;
  img.width = w;
  img.height = h;
  img.depth_format = config_.depth_format;
  auto t0 = std::chrono::steady_clock::now();

  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = cam_ids_[i];
  mjv_updateScene(m_, d, &gl_->opt, nullptr, &cam, mjCAT_STATIC | mjCAT_DYNAMIC, &gl_->scn);
  const mjrRect viewport{0, 0, w, h};
  gl_->scn.flags[mjRND_SEGMENT] = 1;
  gl_->scn.flags[mjRND_IDCOLOR] = 1;
  mjr_render(viewport, &gl_->scn, &gl_->con);
  mjr_readPixels(rgb_buf_.data(), depth_buf_.data(), viewport, &gl_->con);
  timing_.render_ms += ms_since(t0);
  t0 = std::chrono::steady_clock::now();

  // Labels and linear depth, flipped so that row 0 is the top of the image (GL reads bottom-up).
  const double extent = m_->stat.extent;
  const double zn = m_->vis.map.znear * extent, zf = m_->vis.map.zfar * extent;
  img.label.resize(n);
  for (int r = 0; r < h; ++r) {
    const int src_row = h - 1 - r;
    for (int col = 0; col < w; ++col) {
      const int s = src_row * w + col, t = r * w + col;
      const unsigned char* p = &rgb_buf_[3 * s];
      const int segid = p[0] + (p[1] << 8) + (p[2] << 16);
      std::int16_t label = kLabelBackground;
      if (segid > 0 && segid <= gl_->scn.ngeom) {
        const mjvGeom& g = gl_->scn.geoms[segid - 1];
        if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < m_->ngeom) label = geom_label_[g.objid];
      }
      img.label[t] = label;
      const double dz = depth_buf_[s];
      double z = zn / (1.0 - dz * (1.0 - zn / zf));
      if (dz >= 1.0 || z > config_.max_depth_m || segid == 0) z = 0.0;
      depth_lin_[t] = static_cast<float>(z);
    }
  }
  if (config_.noise.enabled) apply_noise(intrinsics(i), depth_lin_);
  if (config_.depth_format == DepthFormat::kUint16Mm) {
    img.depth_mm.resize(n);
    img.depth_m.clear();
    for (int k = 0; k < n; ++k)
      img.depth_mm[k] = static_cast<std::uint16_t>(std::min(65535.0, std::round(depth_lin_[k] * 1000.0)));
  } else {
    img.depth_m.assign(depth_lin_.begin(), depth_lin_.begin() + n);
    img.depth_mm.clear();
  }
  timing_.post_ms += ms_since(t0);

  if (config_.rgb) {
    t0 = std::chrono::steady_clock::now();
    gl_->scn.flags[mjRND_SEGMENT] = 0;
    gl_->scn.flags[mjRND_IDCOLOR] = 0;
    mjr_render(viewport, &gl_->scn, &gl_->con);
    mjr_readPixels(rgb_buf_.data(), nullptr, viewport, &gl_->con);
    img.rgb.resize(static_cast<std::size_t>(n) * 3);
    for (int r = 0; r < h; ++r) std::copy_n(&rgb_buf_[3 * (h - 1 - r) * w], 3 * w, &img.rgb[3 * r * w]);
    timing_.render_ms += ms_since(t0);
  } else {
    img.rgb.clear();
  }
}

void CameraRig::apply_noise(const Intrinsics& k, std::vector<float>& z) {
  const auto& cfg = config_.noise;
  const int w = k.width, h = k.height;
  // A small fast generator (splitmix64 seeded from the rig's engine) keeps the noise cheap and reproducible.
  std::uint64_t state = rng_();
  auto next = [&state]() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  auto uni = [&]() { return (next() >> 11) * 0x1.0p-53; };
  bool have_spare = false;
  double spare = 0;
  auto gauss = [&]() {  // Box-Muller, two values per draw
    if (have_spare) {
      have_spare = false;
      return spare;
    }
    const double u1 = std::max(uni(), 1e-300), u2 = uni();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare = r * std::sin(2 * M_PI * u2);
    have_spare = true;
    return r * std::cos(2 * M_PI * u2);
  };
  auto at = [&](int u, int v) { return static_cast<double>(z[v * w + u]); };
  auto point = [&](int u, int v) {
    const double d = at(u, v);
    return Eigen::Vector3d((u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d);
  };
  std::vector<unsigned char> drop(static_cast<std::size_t>(w) * h, 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double d = at(u, v);
      if (d <= 0) continue;
      if (uni() < cfg.dropout_prob) {
        drop[v * w + u] = 1;
        continue;
      }
      bool edge = u == 0 || v == 0 || u == w - 1 || v == h - 1;
      if (!edge) {
        for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const double dn = at(u + du, v + dv);
          if (dn <= 0 || std::abs(dn - d) > cfg.edge_jump_m) edge = true;
        }
      }
      if (edge) {
        if (uni() < cfg.edge_drop_prob) drop[v * w + u] = 1;
        continue;
      }
      const Eigen::Vector3d n = (point(u + 1, v) - point(u - 1, v)).cross(point(u, v + 1) - point(u, v - 1));
      const Eigen::Vector3d ray = point(u, v);
      const double cosang = std::abs(n.dot(ray)) / (n.norm() * ray.norm() + 1e-12);
      if (cosang < cfg.grazing_cos_min) drop[v * w + u] = 1;
    }
  }
  for (int i = 0; i < w * h; ++i) {
    if (z[i] <= 0) continue;
    if (drop[i]) {
      z[i] = 0;
      continue;
    }
    const double sigma = cfg.sigma_coeff_per_m * z[i] * z[i];
    z[i] = static_cast<float>(std::max(0.0, z[i] + sigma * gauss()));
  }
}

}  // namespace juggler::sim
