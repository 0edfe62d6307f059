#include "daemon/perception/perception.hpp"

#include <chrono>

namespace juggler::perception {

PerceptionConfig load_perception_config(const ConfigNode& root) {
  PerceptionConfig c;
  c.cameras = load_camera_models(root["cameras"]);
  c.frame_rate_hz = root["cameras"].get("rate_hz", 0.0);
  if (!(c.frame_rate_hz >= 0 && c.frame_rate_hz <= 1000))
    root["cameras"]["rate_hz"].fail("expected 0..1000 Hz");
  // The cameras' depth noise spec (the section the simulator renders with): sigma = coeff * z^2 per pixel.
  if (root["cameras"].has("noise")) {
    const ConfigNode n = root["cameras"]["noise"];
    if (n.get("enabled", true)) c.detector.depth_sigma_coeff_per_m = n.get("sigma_coeff_per_m", 0.0);
  }
  if (!root.has("perception")) return c;
  const ConfigNode p = root["perception"];
  p.check_keys({"segmentation", "ball_label", "hsv", "open_px", "erode_px", "ball_radius_m",
                "camera_timeout_s", "gripper_ball_width_tol_mm", "gripper_min_force_n",
                "remove_gripper_points", "fit", "tracker", "seed", "merge_distance_m", "min_blob_pixels"});
  const std::string seg = p.get("segmentation", "label");
  if (seg == "label")
    c.segmentation = Segmentation::kLabel;
  else if (seg == "color")
    c.segmentation = Segmentation::kColor;
  else
    p["segmentation"].fail("expected label or color, got '" + seg + "'");
  c.ball_label = p.get("ball_label", c.ball_label);
  if (p.has("hsv")) {
    const ConfigNode h = p["hsv"];
    h.check_keys({"h", "s", "v"});
    auto range = [&](const char* k, int& lo, int& hi, int max) {
      if (!h.has(k)) return;
      const auto v = h[k].as_doubles(2);
      lo = static_cast<int>(v[0]);
      hi = static_cast<int>(v[1]);
      if (lo < 0 || hi > max) h[k].fail("expected [min, max] within [0, " + std::to_string(max) + "]");
    };
    range("h", c.hsv.h_min, c.hsv.h_max, 180);
    range("s", c.hsv.s_min, c.hsv.s_max, 255);
    range("v", c.hsv.v_min, c.hsv.v_max, 255);
  }
  c.open_px = p.get("open_px", c.open_px);
  c.erode_px = p.get("erode_px", c.erode_px);
  c.ball_radius_m = p.get("ball_radius_m", c.ball_radius_m);
  if (!(c.ball_radius_m > 0.001 && c.ball_radius_m < 0.5))
    p["ball_radius_m"].fail("must be in (0.001, 0.5) m");
  c.camera_timeout_s = p.get("camera_timeout_s", c.camera_timeout_s);
  if (!(c.camera_timeout_s > 0)) p["camera_timeout_s"].fail("must be > 0");
  c.gripper_ball_width_tol_mm = p.get("gripper_ball_width_tol_mm", c.gripper_ball_width_tol_mm);
  c.gripper_min_force_n = p.get("gripper_min_force_n", c.gripper_min_force_n);
  c.remove_gripper_points = p.get("remove_gripper_points", c.remove_gripper_points);
  c.seed = static_cast<std::uint32_t>(p.get("seed", static_cast<int>(c.seed)));
  c.detector.merge_distance_m = p.get("merge_distance_m", c.detector.merge_distance_m);
  c.detector.min_blob_pixels = p.get("min_blob_pixels", c.detector.min_blob_pixels);
  if (p.has("fit")) {
    const ConfigNode f = p["fit"];
    f.check_keys({"inlier_threshold_m", "ransac_iterations", "gauss_newton_iterations", "min_points"});
    auto& q = c.detector.fit;
    q.inlier_threshold_m = f.get("inlier_threshold_m", q.inlier_threshold_m);
    q.ransac_iterations = f.get("ransac_iterations", q.ransac_iterations);
    q.gauss_newton_iterations = f.get("gauss_newton_iterations", q.gauss_newton_iterations);
    q.min_points = f.get("min_points", q.min_points);
    if (!(q.inlier_threshold_m > 0)) f["inlier_threshold_m"].fail("must be > 0");
    if (q.min_points < 3) f["min_points"].fail("must be >= 3");
  }
  if (p.has("tracker")) {
    const ConfigNode t = p["tracker"];
    t.check_keys({"accel_noise_mps2", "min_meas_sigma_m", "gate_chi2", "gate_distance_m", "confirm_hits",
                  "max_coast_s", "init_velocity_sigma_mps", "held_radius_m", "quality_window", "gravity_mps2",
                  "publish_max_coast_s", "floor_z_m", "reacquire_dv_mps", "reacquire_max_gap_s",
                  "release_velocity_sigma_mps", "release_position_sigma_m"});
    auto& q = c.tracker;
    q.accel_noise_mps2 = t.get("accel_noise_mps2", q.accel_noise_mps2);
    q.min_meas_sigma_m = t.get("min_meas_sigma_m", q.min_meas_sigma_m);
    q.gate_chi2 = t.get("gate_chi2", q.gate_chi2);
    q.gate_distance_m = t.get("gate_distance_m", q.gate_distance_m);
    q.confirm_hits = t.get("confirm_hits", q.confirm_hits);
    q.max_coast_s = t.get("max_coast_s", q.max_coast_s);
    q.init_velocity_sigma_mps = t.get("init_velocity_sigma_mps", q.init_velocity_sigma_mps);
    q.release_velocity_sigma_mps = t.get("release_velocity_sigma_mps", q.release_velocity_sigma_mps);
    if (!(q.release_velocity_sigma_mps > 0)) t["release_velocity_sigma_mps"].fail("must be > 0");
    q.release_position_sigma_m = t.get("release_position_sigma_m", q.release_position_sigma_m);
    if (!(q.release_position_sigma_m > 0)) t["release_position_sigma_m"].fail("must be > 0");
    q.held_radius_m = t.get("held_radius_m", q.held_radius_m);
    q.quality_window = t.get("quality_window", q.quality_window);
    q.gravity_mps2 = t.get("gravity_mps2", q.gravity_mps2);
    q.publish_max_coast_s = t.get("publish_max_coast_s", q.publish_max_coast_s);
    q.floor_z_m = t.get("floor_z_m", q.floor_z_m);
    q.reacquire_dv_mps = t.get("reacquire_dv_mps", q.reacquire_dv_mps);
    q.reacquire_max_gap_s = t.get("reacquire_max_gap_s", q.reacquire_max_gap_s);
    if (q.quality_window < 1 || q.quality_window > 64) t["quality_window"].fail("must be in [1, 64]");
  }
  c.detector.fit.radius_m = c.ball_radius_m;
  c.tracker.ball_radius_m = c.ball_radius_m;
  return c;
}

Pipeline::Pipeline(PerceptionConfig config)
    : cfg_(std::move(config)), tracker_(cfg_.tracker), rng_(cfg_.seed) {}

cv::Mat Pipeline::mask(const DecodedFrame& f) const {
  cv::Mat m;
  if (cfg_.segmentation == Segmentation::kLabel) {
    if (f.label.empty() || f.label.size() != f.depth_m.size()) return {};
    m = ball_mask_from_labels(f.label, cfg_.ball_label);
  } else {
    if (f.rgb.empty() || f.rgb.size() != f.depth_m.size()) return {};
    m = ball_mask_from_hsv(f.rgb, cfg_.hsv);
  }
  clean_mask(m, cfg_.open_px, cfg_.erode_px);
  return m;
}

PipelineResult Pipeline::process(const FrameSet& set, const std::vector<ExclusionBox>& exclusions,
                                 const GripperState& gripper) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult r;
  r.utime = set.utime;
  std::vector<CameraFrame> frames;
  for (const auto& f : set.frames) {
    if (f.camera < 0 || f.camera >= static_cast<int>(cfg_.cameras.size()) || f.depth_m.empty()) continue;
    cv::Mat m = mask(f);
    if (m.empty()) continue;
    frames.push_back(CameraFrame{f.camera, f.utime, f.depth_m, m});
  }
  r.num_frames = static_cast<int>(frames.size());
  r.detections = detect_balls(frames, cfg_.cameras, cfg_.detector, exclusions, rng_, &r.timing);
  tracker_.update(set.utime, r.detections, gripper);
  r.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace juggler::perception
