#include "daemon/common/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace juggler {

std::string BSpline::validate(int degree, const std::vector<double>& knots, int n) {
  if (degree < 1 || degree > kMaxSplineDegree)
    return "degree " + std::to_string(degree) + " outside 1.." + std::to_string(kMaxSplineDegree);
  if (n < degree + 1)
    return "need at least degree+1 = " + std::to_string(degree + 1) + " control points, got " +
           std::to_string(n);
  if (static_cast<int>(knots.size()) != n + degree + 1)
    return "need num_control_points + degree + 1 = " + std::to_string(n + degree + 1) + " knots, got " +
           std::to_string(knots.size());
  for (std::size_t i = 0; i < knots.size(); ++i) {
    if (!std::isfinite(knots[i])) return "knot " + std::to_string(i) + " is not finite";
    if (i && knots[i] < knots[i - 1]) return "knots decrease at index " + std::to_string(i);
  }
  for (int i = 1; i <= degree; ++i) {
    if (knots[i] != knots[0] || knots[knots.size() - 1 - i] != knots.back())
      return "knots are not clamped (first and last degree+1 knots must be equal)";
  }
  if (!(knots.back() > knots.front())) return "knot span is empty";
  for (std::size_t i = degree + 1; i + degree + 1 < knots.size(); ++i) {
    // interior knots of multiplicity > degree would break continuity
    int mult = 1;
    while (i + mult < knots.size() && knots[i + mult] == knots[i]) ++mult;
    if (mult > degree - 1 && knots[i] < knots.back())
      return "interior knot multiplicity too high at " + std::to_string(i);
  }
  return "";
}

BSpline::BSpline(int degree, std::vector<double> knots, ControlPoints P)
    : degree_(degree), knots_(std::move(knots)), P_(std::move(P)) {
  const auto why = validate(degree_, knots_, static_cast<int>(P_.rows()));
  if (!why.empty()) throw std::invalid_argument("B-spline: " + why);
  if (!P_.allFinite()) throw std::invalid_argument("B-spline: control points are not finite");
}

std::vector<double> BSpline::uniform_knots(int degree, int n, double duration) {
  std::vector<double> k(n + degree + 1);
  const int interior = n - degree - 1;
  for (int i = 0; i <= degree; ++i) {
    k[i] = 0;
    k[k.size() - 1 - i] = duration;
  }
  for (int i = 1; i <= interior; ++i) k[degree + i] = duration * i / (interior + 1);
  return k;
}

int BSpline::find_span(double t) const {
  const int n = static_cast<int>(P_.rows()) - 1;
  if (t >= knots_[n + 1]) return n;
  if (t <= knots_[degree_]) return degree_;
  // last index with knots[i] <= t
  auto it = std::upper_bound(knots_.begin() + degree_, knots_.begin() + n + 2, t);
  return static_cast<int>(it - knots_.begin()) - 1;
}

namespace {

// Basis functions and their derivatives up to `order` at span `s` (NURBS Book A2.3), into ders[k][j].
template <int P>
void ders_basis(int s, double u, int p, int order, const std::vector<double>& U,
                std::array<std::array<double, P + 1>, 4>& ders) {
  std::array<std::array<double, P + 1>, P + 1> ndu{};
  std::array<double, P + 1> left{}, right{};
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - U[s + 1 - j];
    right[j] = U[s + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  std::array<std::array<double, P + 1>, 2> a{};
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= order; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = (rk >= -1) ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double f = p;
  for (int k = 1; k <= order; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= f;
    f *= (p - k);
  }
}

}  // namespace

JointSample BSpline::evaluate(double t, int order) const {
  JointSample out;
  if (knots_.empty()) return out;
  order = std::clamp(order, 0, std::min(3, degree_));
  t = std::clamp(t, t_begin(), t_end());
  const int s = find_span(t);
  std::array<std::array<double, kMaxSplineDegree + 1>, 4> ders{};
  ders_basis<kMaxSplineDegree>(s, t, degree_, order, knots_, ders);
  JointVector* outs[4] = {&out.q, &out.qd, &out.qdd, &out.qddd};
  for (int k = 0; k <= order; ++k) {
    JointVector acc = JointVector::Zero();
    for (int j = 0; j <= degree_; ++j) acc += ders[k][j] * P_.row(s - degree_ + j).transpose();
    *outs[k] = acc;
  }
  return out;
}

BSpline BSpline::derivative() const {
  if (degree_ < 2) throw std::invalid_argument("B-spline: derivative of degree < 2 not supported");
  const int n = static_cast<int>(P_.rows());
  ControlPoints Q(n - 1, kNumJoints);
  for (int i = 0; i < n - 1; ++i) {
    const double dt = knots_[i + degree_ + 1] - knots_[i + 1];
    if (dt > 0)
      Q.row(i) = (P_.row(i + 1) - P_.row(i)) * (degree_ / dt);
    else
      Q.row(i).setZero();
  }
  std::vector<double> k(knots_.begin() + 1, knots_.end() - 1);
  return BSpline(degree_ - 1, std::move(k), std::move(Q));
}

Eigen::RowVectorXd BSpline::basis_row(double t, int derivative_order) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(P_.rows());
  if (knots_.empty()) return row;
  derivative_order = std::clamp(derivative_order, 0, std::min(3, degree_));
  t = std::clamp(t, t_begin(), t_end());
  const int s = find_span(t);
  std::array<std::array<double, kMaxSplineDegree + 1>, 4> ders{};
  ders_basis<kMaxSplineDegree>(s, t, degree_, derivative_order, knots_, ders);
  for (int j = 0; j <= degree_; ++j) row(s - degree_ + j) = ders[derivative_order][j];
  return row;
}

}  // namespace juggler
