// Least-squares fit of a sphere of known radius to a (partial) point cloud, with RANSAC outlier rejection.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

namespace juggler::perception {

using Points = std::vector<Eigen::Vector3d>;  //!< [m] world frame

//! Result of a fit.
struct SphereFit {
  bool ok = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();          //!< [m]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  //!< [m^2] of the centre
  double rms_m = 0;                                          //!< [m] rms of |p - c| - r over the inliers
  int num_inliers = 0;
  std::vector<int> inliers;  //!< indices into the input points
};

//! Parameters of the fit.
struct SphereFitParams {
  double radius_m = 0.02;             //!< [m] known radius
  double inlier_threshold_m = 0.005;  //!< [m] |dist - r| below this is an inlier
  int ransac_iterations = 40;         //!< minimal samples of 3 points tried
  int gauss_newton_iterations = 8;
  int min_points = 4;           //!< fewer inliers: no fit
  double min_sigma_m = 0.0005;  //!< [m] floor of the per-point sigma used for the covariance
};

//! Gauss-Newton (Levenberg-damped) on sum (|p_i - c| - r)^2 over `indices` (all if empty), from `init`.
//! With `variances` (one per point of `pts`, [m^2]: each point's noise) the sum is weighted by their inverses
//! (floored at min_sigma_m^2) and the covariance is (J^T W J)^-1, times the weighted residuals' reduced chi^2
//! when that is above 1, and at least min_sigma_m^2 (J^T J)^-1.
SphereFit refine_sphere(const Points& pts, const std::vector<int>& indices, const Eigen::Vector3d& init,
                        const SphereFitParams& params, const std::vector<double>* variances = nullptr);

//! RANSAC over minimal 3-point samples (the centre on the side away from `viewpoint`), then Gauss-Newton on
//! the inliers and a final inlier re-selection. `viewpoint` [m] is the camera the points were seen from.
SphereFit fit_sphere_ransac(const Points& pts, const Eigen::Vector3d& viewpoint,
                            const SphereFitParams& params, std::mt19937& rng);

//! The two centres of spheres of radius r through three points (false if none exists).
bool sphere_centers_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            double r, Eigen::Vector3d& c1, Eigen::Vector3d& c2);

}  // namespace juggler::perception
