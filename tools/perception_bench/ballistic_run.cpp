#include "tools/perception_bench/ballistic_run.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "daemon/common/stats.hpp"
#include "daemon/perception/translate.hpp"
#include "sim/cameras/camera_rig.hpp"
#include "sim/cameras/image_translate.hpp"
#include "sim/cameras/test_scene.hpp"

namespace juggler::perception {

namespace {
const Eigen::Vector3d kGravity(0, 0, -9.81);
const Eigen::Vector3d kHidden(0, 0, -5);  // under the floor: out of every camera's sight
}  // namespace

Eigen::Vector3d Flight::at(double t) const {
  const double s = t - t0_s;
  return p0 + v0 * s + 0.5 * kGravity * s * s;
}

Eigen::Vector3d Flight::vel_at(double t) const { return v0 + kGravity * (t - t0_s); }

std::vector<std::vector<Flight>> crossing_volleys(int volleys, int num_balls, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d centre(0.4, 0.0, 0.75);
  std::vector<std::vector<Flight>> out(num_balls);
  for (int v = 0; v < volleys; ++v) {
    for (int k = 0; k < num_balls; ++k) {
      Flight f;
      const double ang = 2 * M_PI * k / num_balls + 0.3 * u(rng);
      const double tf = 0.72 + 0.05 * u(rng);  // [s] flight time
      f.t0_s = 1.0 * v + 0.12 * k + 0.05;
      f.t1_s = f.t0_s + tf;
      const Eigen::Vector3d dir(std::cos(ang), std::sin(ang), 0);
      f.p0 = centre + 0.25 * dir;
      const Eigen::Vector3d target = centre - 0.25 * dir + Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0);
      f.v0 = (target - f.p0) / tf - 0.5 * kGravity * tf;
      out[k].push_back(f);
    }
  }
  return out;
}

namespace {

double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

using juggler::stats::percentile;

}  // namespace

RunResult run_ballistic(const sim::CameraRigConfig& rig_config, const PerceptionConfig& pcfg,
                        const RunOptions& opt) {
  sim::CameraRigConfig rc = rig_config;
  rc.noise.enabled = opt.noise;
  rc.rate_hz = opt.rate_hz;
  sim::TestSceneOptions so;
  so.num_balls = opt.num_balls;
  so.ball_radius_m = pcfg.ball_radius_m;
  mjModel* m = sim::load_model_from_string(sim::test_scene_xml(rc.cameras, so));
  mjData* d = mj_makeData(m);
  RunResult res;
  {
    sim::CameraRig rig(m, rc);
    PerceptionConfig pc = pcfg;
    if (!opt.noise)
      pc.detector.depth_sigma_coeff_per_m = 0;  // noiseless images (as juggler-perception --noise 0)
    Pipeline pipe(pc);
    FrameSetAssembler frames(static_cast<int>(pcfg.cameras.size()),
                             static_cast<std::int64_t>(pcfg.camera_timeout_s * 1e6));
    const auto flights = crossing_volleys(opt.volleys, opt.num_balls, opt.seed);
    std::map<std::pair<int, int>, int> last_id;  // (ball, volley) -> track id
    std::vector<double> latency, cpu;
    double pos_sq = 0, det_sq = 0, vel_sq = 0;
    int det_n = 0, vel_n = 0;
    double render_ms = 0, post_ms = 0;
    std::vector<sim::CameraImages> imgs;
    const int n_frames = static_cast<int>(opt.volleys * 1.0 * opt.rate_hz);
    for (int k = 0; k < n_frames; ++k) {
      const double t = k / opt.rate_hz;
      const std::int64_t utime = std::llround(t * 1e6);
      std::vector<int> active(opt.num_balls, -1);
      for (int b = 0; b < opt.num_balls; ++b) {
        Eigen::Vector3d p = kHidden + Eigen::Vector3d(0.1 * b, 0, 0);
        for (int v = 0; v < static_cast<int>(flights[b].size()); ++v)
          if (t >= flights[b][v].t0_s && t <= flights[b][v].t1_s) {
            p = flights[b][v].at(t);
            active[b] = v;
          }
        sim::set_ball_state(m, d, b, p);
      }
      sim::set_gripper_pos(m, d, {0.4, 0.0, 0.55});
      mj_forward(m, d);
      rig.render(d, utime, imgs);
      render_ms += rig.timing().render_ms;
      post_ms += rig.timing().post_ms;
      // The wire path: encode as the simulator publishes, then decode as juggler-perception receives.
      std::vector<std::vector<std::uint8_t>> wire;
      for (std::size_t i = 0; i < imgs.size(); ++i) {
        const auto arr = sim::to_image_array(imgs[i], k);
        std::vector<std::uint8_t> buf(arr.getEncodedSize());
        arr.encode(buf.data(), 0, static_cast<int>(buf.size()));
        wire.push_back(std::move(buf));
      }
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_ms();
      std::optional<FrameSet> set;
      for (std::size_t i = 0; i < wire.size(); ++i) {
        juggler::image_array_t msg;
        if (msg.decode(wire[i].data(), 0, static_cast<int>(wire[i].size())) < 0)
          throw std::runtime_error("decode");
        DecodedFrame f;
        std::string err;
        if (!decode_image_array(msg, static_cast<int>(i), pcfg.cameras.at(i), f, err))
          throw std::runtime_error("bench frame rejected: " + err);
        if (auto s = frames.add(std::move(f))) set = std::move(s);
      }
      if (!set) continue;
      const PipelineResult r = pipe.process(*set);
      latency.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(thread_cpu_ms() - cpu0);
      ++res.frame_sets;
      // Score against the truth at the set's time.
      const double ts = set->utime * 1e-6;
      for (int b = 0; b < opt.num_balls; ++b) {
        if (active[b] < 0) continue;
        const Flight& f = flights[b][active[b]];
        if (ts - f.t0_s < opt.warmup_s) continue;
        const Eigen::Vector3d p = f.at(ts), v = f.vel_at(ts);
        ++res.samples;
        const Track* best = nullptr;
        double best_d = 0.05;
        for (const auto& tr : pipe.tracker().tracks()) {
          if (!tr.confirmed) continue;
          const double dist = (tr.x.head<3>() - p).norm();
          if (dist < best_d) {
            best_d = dist;
            best = &tr;
          }
        }
        double dd = 0.05;
        for (const auto& det : r.detections) dd = std::min(dd, (det.center - p).norm());
        if (dd < 0.05) {
          det_sq += dd * dd;
          ++det_n;
        }
        if (!best) {
          ++res.missed;
          continue;
        }
        pos_sq += best_d * best_d;
        res.position_max_m = std::max(res.position_max_m, best_d);
        if (best->hits >= 10) {
          vel_sq += (best->x.tail<3>() - v).squaredNorm();
          ++vel_n;
        }
        auto key = std::make_pair(b, active[b]);
        auto it = last_id.find(key);
        if (it != last_id.end() && it->second != best->id) ++res.identity_swaps;
        last_id[key] = best->id;
      }
    }
    const int matched = res.samples - res.missed;
    res.position_rms_m = matched ? std::sqrt(pos_sq / matched) : 0;
    res.detection_rms_m = det_n ? std::sqrt(det_sq / det_n) : 0;
    res.velocity_rms_mps = vel_n ? std::sqrt(vel_sq / vel_n) : 0;
    res.latency_p50_ms = percentile(latency, 0.5);
    res.latency_p99_ms = percentile(latency, 0.99);
    res.latency_max_ms = latency.empty() ? 0 : *std::max_element(latency.begin(), latency.end());
    res.cpu_p50_ms = percentile(cpu, 0.5);
    res.cpu_p99_ms = percentile(cpu, 0.99);
    const double renders = static_cast<double>(n_frames) * rc.cameras.size();
    res.render_ms_per_camera = render_ms / renders;
    res.post_ms_per_camera = post_ms / renders;
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return res;
}

RenderCost measure_render_cost(const sim::CameraRigConfig& rig_config, bool rgb, bool noise, int frames) {
  sim::CameraRigConfig rc = rig_config;
  rc.rgb = rgb;
  rc.noise.enabled = noise;
  mjModel* m = sim::load_model_from_string(sim::test_scene_xml(rc.cameras));
  mjData* d = mj_makeData(m);
  RenderCost cost;
  {
    sim::CameraRig rig(m, rc);
    std::vector<sim::CameraImages> imgs;
    for (int k = 0; k < frames + 3; ++k) {
      for (int b = 0; b < 3; ++b)
        sim::set_ball_state(m, d, b,
                            Eigen::Vector3d(0.3 + 0.1 * b, 0.05 * std::sin(0.1 * k), 1.0 + 0.01 * k));
      mj_forward(m, d);
      rig.render(d, k * 16667, imgs);
      if (k < 3) continue;  // warm-up (first frames compile shaders, fault pages in)
      cost.render_ms += rig.timing().render_ms;
      cost.post_ms += rig.timing().post_ms;
    }
  }
  const double n = static_cast<double>(frames) * rc.cameras.size();
  cost.render_ms /= n;
  cost.post_ms /= n;
  mj_deleteData(d);
  mj_deleteModel(m);
  return cost;
}

}  // namespace juggler::perception
