#include "daemon/perception/sphere_fit.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace juggler::perception {

bool sphere_centers_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            double r, Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d u = b - a, v = c - a, n = u.cross(v);
  const double n2 = n.squaredNorm();
  if (n2 < 1e-14) return false;  // (nearly) collinear
  const Eigen::Vector3d cc = a + (u.squaredNorm() * v.cross(n) + v.squaredNorm() * n.cross(u)) / (2.0 * n2);
  const double h2 = r * r - (cc - a).squaredNorm();
  if (h2 < 0) return false;
  const Eigen::Vector3d off = std::sqrt(h2) * n / std::sqrt(n2);
  c1 = cc + off;
  c2 = cc - off;
  return true;
}

namespace {

int count_inliers(const Points& pts, const Eigen::Vector3d& c, double r, double thr) {
  int k = 0;
  for (const auto& p : pts) k += std::abs((p - c).norm() - r) < thr ? 1 : 0;
  return k;
}

std::vector<int> select_inliers(const Points& pts, const Eigen::Vector3d& c, double r, double thr) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i)
    if (std::abs((pts[i] - c).norm() - r) < thr) idx.push_back(i);
  return idx;
}

}  // namespace

SphereFit refine_sphere(const Points& pts, const std::vector<int>& indices, const Eigen::Vector3d& init,
                        const SphereFitParams& prm, const std::vector<double>* variances) {
  SphereFit fit;
  std::vector<int> idx = indices;
  if (idx.empty())
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) idx.push_back(i);
  if (static_cast<int>(idx.size()) < prm.min_points) return fit;
  const bool weighted = variances && variances->size() == pts.size();
  const double var_min = prm.min_sigma_m * prm.min_sigma_m;
  auto weight = [&](int i) { return weighted ? 1.0 / std::max(var_min, (*variances)[i]) : 1.0; };
  const double r = prm.radius_m;
  Eigen::Vector3d c = init;
  Eigen::Matrix3d jtj;
  double lambda = 1e-6;
  for (int it = 0; it < prm.gauss_newton_iterations; ++it) {
    jtj.setZero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    double cost = 0;
    for (int i : idx) {
      const Eigen::Vector3d d = pts[i] - c;
      const double dist = d.norm();
      if (dist < 1e-9) continue;
      const double res = dist - r, w = weight(i);
      const Eigen::Vector3d j = -d / dist;  // d res / d c
      jtj += w * j * j.transpose();
      jtr += w * j * res;
      cost += w * res * res;
    }
    const double scale = weighted ? jtj.trace() / 3 : 1.0;  // weighted: damping relative to the curvature
    const Eigen::Vector3d step = (jtj + lambda * scale * Eigen::Matrix3d::Identity()).ldlt().solve(-jtr);
    double new_cost = 0;
    for (int i : idx) {
      const double res = (pts[i] - (c + step)).norm() - r;
      new_cost += weight(i) * res * res;
    }
    if (new_cost <= cost) {
      c += step;
      lambda = std::max(1e-9, lambda * 0.1);
      if (step.norm() < 1e-7) break;
    } else {
      lambda *= 10;
    }
  }
  double ss = 0, ssw = 0;
  jtj.setZero();
  Eigen::Matrix3d jtwj = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = pts[i] - c;
    const double dist = std::max(d.norm(), 1e-9), w = weight(i);
    ss += (dist - r) * (dist - r);
    ssw += w * (dist - r) * (dist - r);
    const Eigen::Vector3d j = -d / dist;
    jtj += j * j.transpose();
    jtwj += w * j * j.transpose();
  }
  const int n = static_cast<int>(idx.size());
  fit.ok = true;
  fit.center = c;
  fit.rms_m = std::sqrt(ss / n);
  const Eigen::Matrix3d reg = 1e-9 * Eigen::Matrix3d::Identity();
  const double sigma = std::max(prm.min_sigma_m, std::sqrt(ss / std::max(1, n - 3)));
  fit.covariance = sigma * sigma * (jtj + reg).inverse();
  if (weighted) {
    const Eigen::Matrix3d cw = std::max(1.0, ssw / std::max(1, n - 3)) * (jtwj + reg / var_min).inverse();
    const Eigen::Matrix3d floor = var_min * (jtj + reg).inverse();
    fit.covariance = cw.trace() >= floor.trace() ? cw : floor;
  }
  fit.num_inliers = n;
  fit.inliers = std::move(idx);
  return fit;
}

SphereFit fit_sphere_ransac(const Points& pts, const Eigen::Vector3d& viewpoint, const SphereFitParams& prm,
                            std::mt19937& rng) {
  const int n = static_cast<int>(pts.size());
  if (n < prm.min_points) return {};
  const double r = prm.radius_m, thr = prm.inlier_threshold_m;
  // Candidate from the centroid: a visible hemisphere's mean lies 2r/3 in front of the centre along the ray.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) centroid += p;
  centroid /= n;
  Eigen::Vector3d best = centroid + (2.0 / 3.0) * r * (centroid - viewpoint).normalized();
  int best_count = count_inliers(pts, best, r, thr);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int it = 0; it < prm.ransac_iterations && n >= 3; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    Eigen::Vector3d c1, c2;
    if (!sphere_centers_through(pts[i], pts[j], pts[k], r, c1, c2)) continue;
    const Eigen::Vector3d c = (c1 - viewpoint).norm() > (c2 - viewpoint).norm() ? c1 : c2;
    const int count = count_inliers(pts, c, r, thr);
    if (count > best_count) {
      best_count = count;
      best = c;
    }
  }
  // Refine on a generous inlier set, then on the strict one.
  SphereFit fit = refine_sphere(pts, select_inliers(pts, best, r, 2.0 * thr), best, prm);
  if (!fit.ok) return fit;
  const auto inl = select_inliers(pts, fit.center, r, thr);
  if (static_cast<int>(inl.size()) < prm.min_points) return {};
  return refine_sphere(pts, inl, fit.center, prm);
}

}  // namespace juggler::perception
