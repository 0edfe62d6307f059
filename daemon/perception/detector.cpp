#include "daemon/perception/detector.hpp"

#include <opencv2/imgproc.hpp>

namespace juggler::perception {

Points frame_points(const CameraFrame& f, const CameraModel& cam, double max_depth_m) {
  Points pts;
  for (int v = 0; v < f.depth_m.rows; ++v) {
    const float* z = f.depth_m.ptr<float>(v);
    const unsigned char* m = f.mask.ptr<unsigned char>(v);
    for (int u = 0; u < f.depth_m.cols; ++u)
      if (m[u] && z[u] > 0 && z[u] < max_depth_m) pts.push_back(cam.back_project(u, v, z[u]));
  }
  return pts;
}

namespace {

struct Candidate {
  Eigen::Vector3d center;
  Points points;  // inliers, world frame
  int camera;
  double depth_var_sum = 0;  // [m^2] sum over the points of their depth noise variance
  std::vector<double> var;   // [m^2] each point's depth noise variance
};

bool excluded(const Eigen::Vector3d& p, const std::vector<ExclusionBox>& boxes) {
  for (const auto& b : boxes)
    if (b.contains(p)) return true;
  return false;
}

// Blobs of one frame, each split into sphere candidates by sequential RANSAC.
void frame_candidates(const CameraFrame& f, const CameraModel& cam, const DetectorParams& prm,
                      const std::vector<ExclusionBox>& boxes, std::mt19937& rng, std::vector<Candidate>& out,
                      DetectorTiming& timing) {
  cv::Mat valid = f.mask.clone();
  valid.setTo(0, f.depth_m <= 0);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(valid, labels, stats, centroids, 8, CV_32S);
  std::vector<Points> blobs(n);
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    const float* z = f.depth_m.ptr<float>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (l[u] == 0 || stats.at<int>(l[u], cv::CC_STAT_AREA) < prm.min_blob_pixels) continue;
      if (!(z[u] < prm.max_depth_m)) continue;
      const Eigen::Vector3d p = cam.back_project(u, v, z[u]);
      ++timing.points;
      if (excluded(p, boxes)) {
        ++timing.removed;
        continue;
      }
      blobs[l[u]].push_back(p);
    }
  }
  for (int b = 1; b < n; ++b) {
    Points pts = std::move(blobs[b]);
    for (int round = 0; round < prm.max_balls_per_blob && static_cast<int>(pts.size()) >= prm.fit.min_points;
         ++round) {
      const SphereFit fit = fit_sphere_ransac(pts, cam.origin(), prm.fit, rng);
      if (!fit.ok) break;
      Candidate c{fit.center, {}, f.camera, 0.0, {}};
      std::vector<char> used(pts.size(), 0);
      const Eigen::Isometry3d camera_from_world = cam.world_from_camera.inverse();
      for (int i : fit.inliers) {
        c.points.push_back(pts[i]);
        const double z = (camera_from_world * pts[i]).z(), s = prm.depth_sigma_coeff_per_m * z * z;
        c.depth_var_sum += s * s;
        c.var.push_back(s * s);
        used[i] = 1;
      }
      out.push_back(std::move(c));
      Points rest;
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (!used[i]) rest.push_back(pts[i]);
      pts.swap(rest);
    }
  }
}

}  // namespace

std::vector<BallDetection> detect_balls(const std::vector<CameraFrame>& frames,
                                        const std::vector<CameraModel>& cams, const DetectorParams& prm,
                                        const std::vector<ExclusionBox>& boxes, std::mt19937& rng,
                                        DetectorTiming* timing) {
  DetectorTiming t;
  std::vector<Candidate> cand;
  for (const auto& f : frames) {
    if (f.camera < 0 || f.camera >= static_cast<int>(cams.size())) continue;
    if (f.depth_m.empty() || f.mask.size() != f.depth_m.size()) continue;
    frame_candidates(f, cams[f.camera], prm, boxes, rng, cand, t);
  }
  // Group the cameras' candidates that are the same ball.
  struct Group {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int weight = 0;
    double depth_var_sum = 0;
    Points points;
    std::vector<double> var;  // [m^2] depth noise variance of each point
    unsigned camera_bits = 0;
    Eigen::Vector3d mean() const { return sum / weight; }
  };
  std::vector<Group> groups;
  for (auto& c : cand) {
    Group* g = nullptr;
    for (auto& h : groups)
      if ((h.mean() - c.center).norm() < prm.merge_distance_m) {
        g = &h;
        break;
      }
    if (!g) {
      groups.emplace_back();
      g = &groups.back();
    }
    const int w = static_cast<int>(c.points.size());
    g->sum += w * c.center;
    g->weight += w;
    g->depth_var_sum += c.depth_var_sum;
    g->camera_bits |= 1u << (c.camera & 31);
    g->points.insert(g->points.end(), c.points.begin(), c.points.end());
    g->var.insert(g->var.end(), c.var.begin(), c.var.end());
  }
  std::vector<BallDetection> out;
  for (const auto& g : groups) {
    // With depth noise, each point weighs by its inverse variance (sigma grows as z^2: a camera 1.9 m away
    // has 3.8 times the variance per pixel of one at 1.4 m, where a ball near the hand is seen from), and the
    // covariance is (J^T W J)^-1 or, if the residuals are larger than the noise, scaled up to them
    // (refine_sphere).
    const bool weighted = prm.depth_sigma_coeff_per_m > 0;
    SphereFit fit = refine_sphere(g.points, {}, g.mean(), prm.fit, weighted ? &g.var : nullptr);
    if (!fit.ok) continue;
    BallDetection d;
    d.center = fit.center;
    d.covariance = fit.covariance;
    // Unweighted: the covariance is sigma^2 (J^T J)^-1 with sigma from the residuals (or the floor).
    const int n = fit.num_inliers;
    const double s2_fit =
        std::max(prm.fit.min_sigma_m * prm.fit.min_sigma_m, fit.rms_m * fit.rms_m * n / std::max(1, n - 3));
    const double s2_noise = g.points.empty() ? 0 : g.depth_var_sum / static_cast<double>(g.points.size());
    if (!weighted && s2_noise > s2_fit) d.covariance *= s2_noise / s2_fit;
    d.num_points = fit.num_inliers;
    d.num_cameras = __builtin_popcount(g.camera_bits);
    d.rms_m = fit.rms_m;
    out.push_back(d);
  }
  if (timing) *timing = t;
  return out;
}

}  // namespace juggler::perception
