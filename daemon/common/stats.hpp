// Percentiles of a sample: one definition for every figure the project prints. The value of rank
// round(q (n - 1)) in sorted order: q = 0 the minimum, 0.5 the median, 1 the maximum; 0 for an empty sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <vector>

namespace juggler::stats {

//! The rank percentile(q) takes in a sample of n (n > 0).
inline std::size_t percentile_rank(std::size_t n, double q) {
  const double r = std::round(std::clamp(q, 0.0, 1.0) * static_cast<double>(n - 1));
  return std::min(n - 1, static_cast<std::size_t>(r));
}

//! Percentile q of [first, last), reordering it partially: no allocation (real-time code may call it).
template <class It>
double percentile_in_place(It first, It last, double q) {
  const auto n = static_cast<std::size_t>(std::distance(first, last));
  if (n == 0) return 0;
  const It k = first + static_cast<std::ptrdiff_t>(percentile_rank(n, q));
  std::nth_element(first, k, last);
  return static_cast<double>(*k);
}

//! Percentile q of a copy of `v`.
template <class T>
double percentile(std::vector<T> v, double q) {
  return percentile_in_place(v.begin(), v.end(), q);
}

}  // namespace juggler::stats
