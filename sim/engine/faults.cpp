#include "sim/engine/faults.hpp"

namespace juggler::sim {
namespace {

// SplitMix64 finaliser: a well-mixed 64-bit hash of its input.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

bool drop_packet(std::uint64_t seed, DropStream stream, std::int64_t utime, double fraction) {
  if (!(fraction > 0)) return false;
  if (fraction >= 1) return true;
  const std::uint64_t h =
      mix(mix(seed ^ (static_cast<std::uint64_t>(stream) << 56)) ^ static_cast<std::uint64_t>(utime));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // uniform in [0, 1)
  return u < fraction;
}

Eigen::Vector3d release_perturbation(const Eigen::Vector3d& vel_mps, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double s = sigma * vel_mps.norm();
  Eigen::Vector3d dv;
  for (int k = 0; k < 3; ++k) dv(k) = s * n(rng);
  return dv;
}

}  // namespace juggler::sim
